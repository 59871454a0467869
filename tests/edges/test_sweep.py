"""Sweeps: common random numbers, runners that agree bit for bit, resume, and the command."""

from __future__ import annotations

import csv
import io
import json
import math
import random
import sys
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy import stats

import pacexec._edges.sweep.spec as sweep_spec
from pacexec import load_scenario, parse_scenario, run_mission_sync
from pacexec._edges.cli import main
from pacexec._edges.sweep import (
    MeanCI,
    MissionRow,
    Progress,
    ResultStore,
    SweepRun,
    SweepSpec,
    SweepTask,
    TaskResult,
    aggregate,
    dask_runner,
    format_table,
    parse_p_range,
    process_pool_runner,
    run_inline,
    run_sweep,
    run_task,
    task_world,
)
from pacexec._errors import ScenarioError
from pacexec._model.world import vision_sigma
from tests.support import one_core_each

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "scenarios" / "default.yaml"
SCENARIO = load_scenario(DEFAULT)
#: A made-up reference: tests that compare aggregates need not solve the DP.
FAKE_OPTIMAL = {0.2: 60.0, 0.6: 50.0}


def small_spec(samples: int = 3, **changes: Any) -> SweepSpec:
    settings: dict[str, Any] = {"p_values": (0.2, 0.6), "samples": samples, "seed": 7}
    settings.update(changes)
    return SweepSpec(SCENARIO, **settings)


class Recording:
    """A runner that runs inline and remembers which tasks it was given."""

    def __init__(self) -> None:
        self.tasks: list[SweepTask] = []

    def __call__(self, spec: SweepSpec, tasks: Sequence[SweepTask]) -> Iterator[TaskResult]:
        self.tasks.extend(tasks)
        return run_inline(spec, tasks)


class Interrupted:
    """A runner that finishes ``after`` tasks and then raises KeyboardInterrupt (Ctrl-C)."""

    def __init__(self, after: int) -> None:
        self.after = after

    def __call__(self, spec: SweepSpec, tasks: Sequence[SweepTask]) -> Iterator[TaskResult]:
        for done, result in enumerate(run_inline(spec, tasks)):
            if done == self.after:
                raise KeyboardInterrupt
            yield result


class TestParsePRange:
    """``--p`` takes start:stop:step or a list of p values strictly between 0 and 1."""

    def test_a_range_includes_its_stop_and_gives_round_values(self) -> None:
        values = parse_p_range("0.05:0.95:0.05")

        assert len(values) == 19
        assert values[:3] == (0.05, 0.1, 0.15)
        assert values[-1] == 0.95

    def test_a_list_is_taken_as_given(self) -> None:
        assert parse_p_range("0.4,0.1") == (0.4, 0.1)

    @pytest.mark.parametrize(
        "text", ["0:1:0.1", "0.5:0.1:0.1", "0.1:0.5:0", "a:b:c", "0.1:0.5", "", "0.2,0.2", "1.5"]
    )
    def test_anything_else_is_a_mistake_that_names_the_option(self, text: str) -> None:
        with pytest.raises(ScenarioError, match=r"^--p: "):
            parse_p_range(text)


class TestCommonRandomNumbers:
    """Every strategy and every p meets the same width draw and the same noise draws."""

    def test_the_ith_observation_of_every_strategy_uses_the_ith_standard_normal(self) -> None:
        spec = small_spec(p_values=(0.25,))
        scenario, width, mission_seed = task_world(spec, SweepTask(0.25, 2))
        noise_seq = np.random.SeedSequence(mission_seed).spawn(2)[1]
        draws = np.random.default_rng(noise_seq).standard_normal(16)
        observed = 0
        for strategy in spec.strategies:
            result = run_mission_sync(scenario, strategy=strategy, clock="virtual")
            assert result.true_width == width
            for i, obs in enumerate(result.observations):
                s = float(vision_sigma(scenario.world, obs.position))
                assert obs.measurement == pytest.approx(width + s * draws[i], abs=1e-12)
            observed += len(result.observations)
        assert observed > len(spec.strategies)  # some mission looked more than once

    def test_the_width_is_the_same_standard_normal_at_every_p(self) -> None:
        spec = small_spec(p_values=(0.05, 0.5, 0.95))
        us, seeds = set(), set()
        for p in spec.p_values:
            scenario, width, mission_seed = task_world(spec, SweepTask(p, 4))
            world = scenario.world
            us.add(round((width - world.prior_mean) / world.sigma0, 12))
            seeds.add(mission_seed)

        assert (len(us), len(seeds)) == (1, 1)

    def test_samples_meet_different_worlds_and_seeds_give_other_ones(self) -> None:
        widths = {task_world(small_spec(), SweepTask(0.5, n))[1] for n in range(5)}
        other = task_world(small_spec(seed=8), SweepTask(0.5, 0))[1]

        assert len(widths) == 5
        assert other not in widths

    def test_a_task_records_what_each_strategy_met_and_did(self) -> None:
        spec = small_spec()
        task = SweepTask(0.6, 1)
        scenario, width, mission_seed = task_world(spec, task)

        result = run_task(spec, task)

        assert (result.p, result.sample, result.true_width) == (0.6, 1, width)
        assert result.mission_seed == mission_seed == scenario.seed
        for row in result.missions:
            mission = run_mission_sync(scenario, strategy=row.strategy, clock="virtual")
            assert (row.mission_time, row.idle_time, row.route, row.cycles) == (
                mission.mission_time,
                mission.idle_time,
                mission.route,
                mission.cycles,
            )

    def test_a_width_of_zero_or_less_is_run_as_an_impassable_gate(self) -> None:
        spec = small_spec(p_values=(0.05,), samples=200)
        task = next(t for t in spec.tasks() if task_world(spec, t)[1] <= 0.0)

        result = run_task(spec, task)

        assert result.true_width <= 0.0
        assert {m.route for m in result.missions} == {"detour"}
        assert {m.outcome for m in result.missions} == {"normal"}


def result_of(p: float, sample: int, width: float, **times: float) -> TaskResult:
    missions = tuple(
        MissionRow(s, t, 0.0, 0.0, "gate", 1, 1, 1, "normal") for s, t in times.items()
    )
    return TaskResult(p, sample, width, sample, missions)


class TestAggregate:
    """Per-p means with 95% intervals, the paired saving, and ratios to the reference."""

    def test_mean_ci_is_the_student_t_interval(self) -> None:
        data = [3.0, 5.0, 4.0, 9.0, 1.0]
        low, high = stats.t.interval(0.95, 4, loc=np.mean(data), scale=stats.sem(data))

        ci = MeanCI.of(data)

        assert (ci.mean, ci.n) == (4.4, 5)
        assert ci.half_width == pytest.approx((high - low) / 2)

    def test_a_control_variate_removes_the_spread_it_explains(self) -> None:
        control = [1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
        values = [30.0 + 50.0 * (1.0 - c) for c in control]  # gate 30 s, detour 80 s

        ci = MeanCI.controlled(values, control, 0.25, min_samples=3)

        assert ci.mean == pytest.approx(30.0 + 50.0 * 0.75)
        assert ci.half_width == pytest.approx(0.0, abs=1e-9)

    def test_a_control_variate_is_not_trusted_on_a_handful_of_worlds(self) -> None:
        control = [1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
        values = [30.0 + 50.0 * (1.0 - c) for c in control]

        assert MeanCI.controlled(values, control, 0.25) == MeanCI.of(values)

    def test_the_saving_is_paired_by_world(self) -> None:
        spec = small_spec(samples=3, p_values=(0.2,), strategies=("parallel", "sequential"))
        results = [
            result_of(0.2, 0, 0.9, parallel=40.0, sequential=41.0),
            result_of(0.2, 1, 0.5, parallel=100.0, sequential=103.0),
            result_of(0.2, 2, 0.8, parallel=50.0, sequential=52.0),
        ]

        [point] = aggregate(spec, results, {0.2: 50.0})

        assert point.saved == MeanCI.of([1.0, 3.0, 2.0])
        assert point.mission_time["parallel"] == MeanCI.of([40.0, 100.0, 50.0])
        assert point.ratio_to_optimal("parallel") == point.controlled["parallel"].scaled(1 / 50)

    def test_every_strategy_s_saving_over_sequential_is_paired_by_world(self) -> None:
        spec = small_spec(samples=2, p_values=(0.2,), strategies=("sequential", "hiding"))
        results = [
            result_of(0.2, 0, 0.9, sequential=41.0, hiding=33.0),
            result_of(0.2, 1, 0.5, sequential=103.0, hiding=96.0),
        ]

        [point] = aggregate(spec, results, {0.2: 50.0})

        assert point.saved is None  # no parallel: no sequential - parallel
        assert point.saved_vs_sequential == {"hiding": MeanCI.of([8.0, 7.0])}
        assert set(point.idle) == {"sequential", "hiding"}
        table = format_table([point], spec.strategies)
        assert "time saved over sequential [s], paired ± 95% CI" in table
        assert "mean idle time [s] (robot standing while planning)" in table

    def test_on_a_map_the_strata_follow_the_maps_robot_width(self) -> None:
        """A world of width 0.6 m is passable for a map's 0.5 m robot (the corridor's default
        robot, 0.7 m, would call it impassable)."""
        text = (ROOT / "scenarios" / "maps" / "office.yaml").read_text()
        assert "  robot_width: 0.7\n" in text
        on_map = parse_scenario(text.replace("  robot_width: 0.7\n", "  robot_width: 0.5\n"))
        assert on_map.world.robot_width == 0.7
        spec = SweepSpec(on_map, (0.2,), 2, strategies=("sequential",))
        results = [result_of(0.2, 0, 0.6, sequential=40.0), result_of(0.2, 1, 0.4, sequential=90.0)]

        [point] = aggregate(spec, results, {0.2: 30.0})

        assert point.controlled["sequential"].strata == (1, 1)
        assert point.controlled["sequential"].mean == pytest.approx(0.2 * 40.0 + 0.8 * 90.0)

    def test_the_default_spec_runs_the_paper_s_four(self) -> None:
        spec = SweepSpec(SCENARIO, (0.2,), 1)
        assert spec.strategies == ("parallel", "sequential", "oracle", "naive")

    def test_the_order_of_results_does_not_change_a_bit(self) -> None:
        spec = small_spec(samples=4)
        results = list(run_inline(spec, spec.tasks()))
        shuffled = results[:]
        random.Random(3).shuffle(shuffled)

        assert aggregate(spec, shuffled, FAKE_OPTIMAL) == aggregate(spec, results, FAKE_OPTIMAL)

    def test_the_reference_is_the_optimal_plan_of_each_p(self) -> None:
        from pacexec import optimal_plan

        spec = small_spec(samples=1, p_values=(0.4,))
        [point] = aggregate(spec, run_inline(spec, spec.tasks()))

        assert point.optimal_cost == optimal_plan(SCENARIO.world).optimal_cost


def local_cluster(distributed: Any) -> Any:
    """A cluster of in-process workers (threads): up in about 2 s, no warnings to filter.

    Its HTTP server takes a free port (``:0``): the scheduler starts one even without a
    dashboard, on 8787 by default, so any other cluster on the machine failed this test.
    """
    return distributed.LocalCluster(
        n_workers=1, threads_per_worker=2, processes=False, dashboard_address=":0"
    )


@pytest.fixture(scope="module")
def inline_sweep() -> SweepRun:
    """The inline sweep of ``small_spec(samples=3)``: the reference of every runner's."""
    return run_sweep(small_spec(samples=3), runner=run_inline, optimal=FAKE_OPTIMAL)


@one_core_each
class TestRunners:
    """A process pool and a Dask cluster give the inline results, bit for bit."""

    def test_a_process_pool_of_two_gives_the_inline_results(self, inline_sweep: SweepRun) -> None:
        spec, inline = small_spec(samples=3), inline_sweep

        pooled = run_sweep(spec, runner=process_pool_runner(2, batch=2), optimal=FAKE_OPTIMAL)

        assert pooled.results == inline.results
        assert pooled.points == inline.points

    def test_a_dask_cluster_gives_the_local_results_through_client_and_address(
        self, capsys: pytest.CaptureFixture[str], inline_sweep: SweepRun
    ) -> None:
        distributed = pytest.importorskip("distributed")
        spec, inline = small_spec(samples=3), inline_sweep
        # In-process workers (threads): a cluster up in about 2 s, no warnings to filter.
        cluster = local_cluster(distributed)
        with cluster, distributed.Client(cluster) as client:
            by_client = run_sweep(spec, runner=dask_runner(client), optimal=FAKE_OPTIMAL)
            by_address = run_sweep(
                spec, runner=dask_runner(cluster.scheduler_address), optimal=FAKE_OPTIMAL
            )
            argv = ["sweep", str(DEFAULT), "--p", "0.2,0.6", "--samples", "3", "--seed", "7"]
            status = main([*argv, "--scheduler", cluster.scheduler_address])
            status_local = main([*argv, "--workers", "1"])

        assert by_client.results == inline.results
        assert by_address.results == inline.results
        assert by_client.points == inline.points
        out = capsys.readouterr().out.splitlines()
        assert (status, status_local) == (0, 0)
        assert out[: len(out) // 2] == out[len(out) // 2 :]  # the same table both ways

    def test_two_clients_of_one_cluster_sweeping_the_same_spec_keep_their_own_data(self) -> None:
        # The data a sweep scatters is its own: with keys named by content, one client's release
        # of the spec took it from the next client's tasks ("lost dependencies") about one
        # round in five, so 30 rounds back to back failed all but certainly.
        distributed = pytest.importorskip("distributed")
        spec = small_spec(samples=1, p_values=(0.6,))
        tasks = spec.tasks()
        inline = sorted(run_inline(spec, tasks), key=lambda r: r.key)
        cluster = local_cluster(distributed)
        with cluster, distributed.Client(cluster) as client:
            for _ in range(30):
                by_client = sorted(dask_runner(client)(spec, tasks), key=lambda r: r.key)
                by_address = sorted(
                    dask_runner(cluster.scheduler_address)(spec, tasks), key=lambda r: r.key
                )

                assert by_client == inline
                assert by_address == inline

    def test_a_scheduler_that_cannot_be_reached_is_a_one_line_mistake(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        status = main(
            ["sweep", str(DEFAULT), "--samples", "1", "--p", "0.5", "--scheduler", "tcp://bad:"]
        )

        err = capsys.readouterr().err
        assert status == 2
        assert err.startswith("pacexec: error: --scheduler: cannot connect to 'tcp://bad:'")
        assert err.count("\n") == 1


class TestResume:
    """Finished tasks are kept on disk; a resumed sweep runs only the others."""

    def test_an_interrupted_sweep_resumes_to_the_same_aggregate(self, tmp_path: Path) -> None:
        spec = small_spec(samples=4)
        whole = run_sweep(spec, runner=run_inline, optimal=FAKE_OPTIMAL)
        with pytest.raises(KeyboardInterrupt):
            run_sweep(spec, out=tmp_path, runner=Interrupted(after=3), optimal=FAKE_OPTIMAL)
        kept = {r.key for r in ResultStore(tmp_path, spec).load()}
        assert len(kept) == 3
        recording = Recording()

        resumed = run_sweep(spec, out=tmp_path, runner=recording, optimal=FAKE_OPTIMAL)

        assert {(t.p, t.sample) for t in recording.tasks} == {
            (t.p, t.sample) for t in spec.tasks()
        } - kept
        assert len(recording.tasks) == len(spec.tasks()) - 3
        assert (resumed.resumed, resumed.ran) == (3, 5)
        assert resumed.results == whole.results
        assert resumed.points == whole.points

    def test_a_finished_sweep_runs_nothing_again(self, tmp_path: Path) -> None:
        spec = small_spec(samples=2)
        first = run_sweep(spec, out=tmp_path, runner=run_inline, optimal=FAKE_OPTIMAL)
        recording = Recording()

        again = run_sweep(spec, out=tmp_path, runner=recording, optimal=FAKE_OPTIMAL)

        assert recording.tasks == []
        assert again.points == first.points

    def test_a_line_cut_short_by_an_interruption_is_not_a_finished_task(
        self, tmp_path: Path
    ) -> None:
        spec = small_spec(samples=2)
        run_sweep(spec, out=tmp_path, runner=run_inline, optimal=FAKE_OPTIMAL)
        store = tmp_path / "results.jsonl"
        lines = store.read_text().splitlines(keepends=True)
        store.write_text("".join(lines[:-1]) + lines[-1][:20])
        recording = Recording()

        run_sweep(spec, out=tmp_path, runner=recording, optimal=FAKE_OPTIMAL)

        last = json.loads(lines[-1])
        assert recording.tasks == [SweepTask(last["p"], last["sample"])]

    def test_more_samples_reuse_the_finished_ones(self, tmp_path: Path) -> None:
        run_sweep(small_spec(samples=2), out=tmp_path, runner=run_inline, optimal=FAKE_OPTIMAL)
        recording = Recording()

        run_sweep(small_spec(samples=3), out=tmp_path, runner=recording, optimal=FAKE_OPTIMAL)

        assert recording.tasks == [SweepTask(0.2, 2), SweepTask(0.6, 2)]

    def test_a_folder_of_another_sweep_is_refused(self, tmp_path: Path) -> None:
        run_sweep(small_spec(samples=1), out=tmp_path, runner=run_inline, optimal=FAKE_OPTIMAL)

        with pytest.raises(ScenarioError, match=r"^--out: .* holds a sweep of other parameters"):
            run_sweep(small_spec(samples=1, seed=8), out=tmp_path, runner=run_inline)

    def test_another_version_of_pacexec_is_another_sweep(
        self, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        # The version comes from the installed distribution's metadata, not the package root.
        spec = small_spec()
        before = spec.fingerprint()
        monkeypatch.setattr(sweep_spec, "version", lambda name: f"{name} 99.0")

        assert spec.fingerprint() != before

    def test_a_consistency_criterion_is_another_sweep_and_strict_the_sweep_before_it(
        self,
    ) -> None:
        spec = small_spec()
        gain = SweepSpec(SCENARIO.with_overrides(consistency="expected-gain"), (0.2, 0.6), 3, 7)

        assert gain.fingerprint() != spec.fingerprint()
        # a store written before the field existed holds no such key: strict leaves it out
        assert "consistency" not in sweep_spec._identity(SCENARIO)
        assert sweep_spec._identity(gain.scenario)["consistency"] == "expected-gain"


class TtyStream(io.StringIO):
    def isatty(self) -> bool:
        return True


class TestProgress:
    """Long sweeps show a progress bar on a terminal and nothing elsewhere."""

    def test_a_terminal_sees_a_bar_that_ends_on_its_own_line(self) -> None:
        stream = TtyStream()
        bar = Progress(4, 1, stream)
        for _ in range(3):
            bar.advance()

        frames = stream.getvalue().split("\r")[1:]
        assert frames[0] == f"sweep [{'#' * 7}{'-' * 23}] 1/4 tasks  25%"
        assert frames[-1] == f"sweep [{'#' * 30}] 4/4 tasks 100%\n"

    def test_elsewhere_it_writes_nothing(self) -> None:
        stream = io.StringIO()
        bar = Progress(2, 0, stream)
        bar.advance()
        bar.advance()

        assert stream.getvalue() == ""


class TestCommand:
    """``pacexec sweep`` prints a table, writes CSV and PNG, and exits 2 on a mistake."""

    def test_it_prints_the_table_and_writes_the_csv_and_the_plot(
        self, tmp_path: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        csv_path, png = tmp_path / "fig12.csv", tmp_path / "fig12.png"
        argv = ["sweep", str(DEFAULT), "--p", "0.3,0.7", "--samples", "2", "--workers", "1"]
        files = ["--csv", str(csv_path), "--plot", str(png), "--out", str(tmp_path / "store")]
        status = main([*argv, *files])

        out, err = capsys.readouterr()
        assert status == 0
        assert err == (  # what it wrote, on stderr (stdout is the table)
            f"pacexec sweep: wrote the table (CSV) to {csv_path}\n"
            f"pacexec sweep: wrote the chart to {png}\n"
            f"pacexec sweep: {tmp_path / 'store' / 'results.jsonl'} holds the 4 finished tasks "
            "(the same command resumes)\n"
        )
        lines = out.splitlines()
        assert lines[0].endswith(": 2 p values x 2 worlds, seed 0, 4 tasks (4 run, 0 resumed)")
        assert lines[1] == "mean mission time [s] ± 95% CI"
        assert lines[2].split() == [
            "p", "optimal", "parallel", "sequential", "naive",
            "hiding", "sliced", "prepared", "sliced-nearest", "goodwin", "saved", "seq-par",
        ]  # fmt: skip
        assert [line.split()[0] for line in lines[3:5]] == ["0.3", "0.7"]
        with csv_path.open() as handle:
            rows = list(csv.DictReader(handle))
        assert [(r["p"], r["samples"], r["faults"]) for r in rows] == [
            ("0.3", "2", "0"),
            ("0.7", "2", "0"),
        ]
        assert math.isfinite(float(rows[0]["parallel_ratio"]))
        assert math.isfinite(float(rows[0]["hiding_idle"]))
        assert math.isfinite(float(rows[0]["hiding_saved_vs_seq"]))
        assert "sequential_saved_vs_seq" not in rows[0]
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    @pytest.mark.parametrize(
        ("extra", "message"),
        [
            (["--p", "0:1:0.1"], "--p: every p must lie strictly between 0 and 1"),
            (["--samples", "0"], "--samples: must be at least 1, got 0"),
            (["--workers", "0"], "--workers: must be at least 1, got 0"),
            (["--seed", "-1"], "--seed: must be >= 0, got -1"),
            (["--strategies", "fast"], "argument --strategies: invalid choice: 'fast'"),
            (["--workers", "2", "--scheduler", "tcp://x:1"], "--workers: applies to the local"),
            (["--csv", "/no/such/dir/x.csv"], "--csv: no such folder: /no/such/dir"),
        ],
    )
    def test_a_mistake_is_one_line_and_exit_status_2(
        self, extra: list[str], message: str, capsys: pytest.CaptureFixture[str]
    ) -> None:
        argv = ["sweep", str(DEFAULT), "--samples", "1", "--p", "0.5"]
        # argparse keeps the last --samples/--p, so extra ones override the defaults above.
        status = main([*argv, *extra])

        err = capsys.readouterr().err
        assert status == 2
        assert err.startswith(f"pacexec: error: {message}")
        assert err.count("\n") == 1

    def test_a_plot_without_matplotlib_is_refused_before_any_task_runs(
        self, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
    ) -> None:
        monkeypatch.setitem(sys.modules, "matplotlib", None)
        argv = ["sweep", str(DEFAULT), "--samples", "1", "--p", "0.5", "--workers", "1"]
        status = main([*argv, "--plot", str(tmp_path / "f.png"), "--out", str(tmp_path / "s")])

        assert status == 2
        assert capsys.readouterr().err == (
            "pacexec: error: --plot: charts need the plot extra (matplotlib): "
            "pip install 'pacexec[plot]', or from a clone pip install '.[plot]'\n"
        )
        assert not (tmp_path / "s").exists()

    def test_a_missing_scenario_names_the_file(self, capsys: pytest.CaptureFixture[str]) -> None:
        status = main(["sweep", "no-such.yaml", "--samples", "1"])

        assert status == 2
        assert capsys.readouterr().err == "pacexec: error: no-such.yaml: no such file\n"

    def test_the_run_help_lists_the_sweep_command(self, capsys: pytest.CaptureFixture[str]) -> None:
        assert main(["--help"]) == 0
        assert "pacexec sweep SCENARIO --samples N" in capsys.readouterr().out
