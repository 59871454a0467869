"""Rough edges of the command line and its files: each class pins one, and fails without its fix.

The command line runs in-process except where a process must be signalled or a stream's
encoding set.
"""

from __future__ import annotations

import asyncio
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

from pacexec._edges.cli import main
from tests.edges.test_hostile import TCP, _with_fake_server
from tests.support import one_core_each

ROOT = Path(__file__).resolve().parents[2]
TINY = ROOT / "scenarios" / "tiny.yaml"
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


def cli(capsys: pytest.CaptureFixture[str], *argv: str | Path) -> tuple[int, str, str]:
    status = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def refused(capsys: pytest.CaptureFixture[str], *argv: str | Path) -> str:
    """The one line of a mistake: exit 2, nothing on stdout, no traceback."""
    status, out, err = cli(capsys, *argv)
    assert (status, out) == (2, ""), err
    assert err.count("\n") == 1, err
    assert err.startswith("pacexec: error: ")
    return err.removeprefix("pacexec: error: ").rstrip("\n")


def _children(parent: int) -> set[int]:
    found = set()
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == parent and fields[0] != "Z":
            found.add(int(stat.parent.name))
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@one_core_each
class TestTwoCtrlCsDuringAPoolSweep:
    """Two SIGINTs 50 ms apart to the process group (a terminal's) end a pool sweep at once."""

    def test_the_sweep_exits_130_in_seconds_and_its_workers_are_gone(self, tmp_path: Path) -> None:
        folder = tmp_path / "D"
        argv = [sys.executable, "-m", "pacexec", "sweep", str(TINY), "--p", "0.5"]
        proc = subprocess.Popen(
            [*argv, "--samples", "64", "--workers", "2", "--out", str(folder)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=ENV,
            start_new_session=True,
        )
        try:
            deadline = time.monotonic() + 60.0
            while not (folder / "results.jsonl").exists():  # the workers are at work
                assert time.monotonic() < deadline, "the sweep did not start"
                assert proc.poll() is None, proc.communicate()
                time.sleep(0.1)
            workers = _children(proc.pid)
            os.killpg(proc.pid, signal.SIGINT)
            time.sleep(0.05)
            os.killpg(proc.pid, signal.SIGINT)
            _, err = proc.communicate(timeout=20.0)
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()

        assert proc.returncode == 130
        assert "Traceback" not in err
        assert err.strip().splitlines()[-1] == "pacexec: interrupted"
        deadline = time.monotonic() + 5.0  # the resource tracker exits once its pipe closes
        while any(_alive(pid) for pid in workers) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert [pid for pid in workers if _alive(pid)] == []


class TestTheScenarioIsReadOnlyToItsLimit:
    """A scenario is read to 100,000 characters and one more: /dev/zero is refused at once."""

    @pytest.mark.skipif(not Path("/dev/zero").exists(), reason="needs /dev/zero")
    def test_dev_zero_is_refused_in_a_second(self, capsys: pytest.CaptureFixture[str]) -> None:
        began = time.perf_counter()
        line = refused(capsys, "/dev/zero")
        assert time.perf_counter() - began < 1.0
        assert line == "/dev/zero: more than 100,000 characters; expected at most 100,000"

    @pytest.mark.skipif(not Path("/dev/zero").exists(), reason="needs /dev/zero")
    def test_a_link_to_dev_zero_is_refused_too(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        link = tmp_path / "zero.yaml"
        link.symlink_to("/dev/zero")
        assert "more than 100,000 characters" in refused(capsys, link)

    def test_a_300_mb_file_is_not_read_whole(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        big = tmp_path / "big.yaml"
        with big.open("wb") as handle:
            handle.truncate(300_000_000)  # sparse: no disk space, but read_text would read it all
        began = time.perf_counter()
        assert "more than 100,000 characters" in refused(capsys, big)
        assert time.perf_counter() - began < 1.0

    def test_a_document_at_the_limit_is_still_read(self, tmp_path: Path) -> None:
        from pacexec import load_scenario

        path = tmp_path / "long.yaml"
        text = TINY.read_text()
        path.write_text(text + "#" * (100_000 - len(text) - 1) + "\n")
        assert load_scenario(path).world.x_star == 1.0


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="named pipes")
class TestAPipeWithNoWriter:
    """A named pipe as the scenario: its missing writer is said, then its text is read."""

    @pytest.mark.slow
    def test_the_wait_is_said_and_the_scenario_runs_once_written(self, tmp_path: Path) -> None:
        pipe = tmp_path / "scenario.yaml"
        os.mkfifo(pipe)
        proc = subprocess.Popen(
            [sys.executable, "-m", "pacexec", str(pipe), "--json"],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=ENV,
        )
        try:
            assert proc.stderr is not None
            line = proc.stderr.readline()  # blocks until the notice, which comes first
            assert line == (
                f"pacexec: {pipe} is a pipe with no writer yet; waiting for one (Ctrl-C to stop)\n"
            )
            pipe.write_text(TINY.read_text())
            out, _ = proc.communicate(timeout=60.0)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
        assert proc.returncode == 0
        assert '"strategy": "hiding"' in out


class TestTheTcpExampleAgainstAHostilePeer:
    """A reply nested too deeply breaks the link at once; a reply's ``"id": true`` is no id."""

    def test_a_deeply_nested_reply_fails_every_call_at_once(self) -> None:
        async def calls(robot: Any) -> list[str]:
            said = []
            for _ in range(2):
                try:
                    await asyncio.wait_for(robot.position(), 5.0)
                except ConnectionResetError as exc:
                    said.append(str(exc))
            return said

        began = time.monotonic()
        said = asyncio.run(_with_fake_server(lambda _r: b"[" * 50_000 + b"\n", calls))
        assert time.monotonic() - began < 2.0
        assert len(said) == 2
        assert said[0].startswith("the link to the robot broke: the robot server sent not JSON")
        assert "nested too deeply" in said[0]

    def test_the_server_rejects_a_deeply_nested_request_and_goes_on(self) -> None:
        async def session() -> list[Any]:
            async with TCP.RobotServer(TCP.WORLD, true_width=0.9, seed=0, drop_after=None) as s:
                reader, writer = await asyncio.open_connection("127.0.0.1", s.port)
                replies = []
                for line in (b"[" * 50_000 + b"\n", b'{"id": 2, "op": "position"}\n'):
                    writer.write(line)
                    replies.append(json.loads(await reader.readline()))
                writer.close()
                await writer.wait_closed()
                return replies

        replies = asyncio.run(session())
        assert replies[0]["id"] is None
        assert replies[0]["error"].startswith("not JSON (nested too deeply)")
        assert replies[1] == {"id": 2, "x": TCP.WORLD.x0}  # not moved: where it starts

    def test_a_reply_with_id_true_answers_no_request(self) -> None:
        def true_id(_request: dict[str, Any]) -> bytes:
            return b'{"id": true, "x": 5.0}\n'

        async def call(robot: Any) -> str:
            try:
                await asyncio.wait_for(robot.position(), 0.3)
            except TimeoutError:
                return "no answer"
            return "answered"

        assert asyncio.run(_with_fake_server(true_id, call)) == "no answer"


class TestASampledWidthBelowZero:
    """A width <= 0 drawn from the prior is a closed gate: the run and its versus line finish."""

    def test_p010_with_seed_98_prints_its_versus_line_and_exits_0(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        status, out, err = cli(capsys, ROOT / "scenarios" / "p010.yaml", "--seed", "98")

        assert (status, err) == (0, "")
        assert "true gate width -0.029 m (sampled from the prior; impassable" in out
        assert "a width <= 0 drawn from the prior is a closed gate" in out
        assert "  versus     sequential takes 98.40 s on the same world: hiding saved 7.45 s" in out

    def test_the_versus_baseline_is_the_sequential_mission_of_the_same_seed(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        p010 = ROOT / "scenarios" / "p010.yaml"
        _, alone, _ = cli(capsys, p010, "--seed", "98", "--strategy", "sequential")

        assert "  mission    98.40 s = motion 88.00" in alone


def _spec_with_data(path: Path | None) -> Any:
    from pacexec import Scenario
    from pacexec._edges.sweep import SweepSpec

    scenario = Scenario.model_validate({"planner": {"data": None if path is None else str(path)}})
    return SweepSpec(scenario, p_values=(0.5,), samples=1)


class TestTheFingerprintSeesWhatDecidesResults:
    """A store's fingerprint holds the data set's contents and the code, not a path."""

    def test_one_data_path_with_other_contents_is_another_sweep(self, tmp_path: Path) -> None:
        data = tmp_path / "data.npz"
        data.write_bytes(b"one data set")
        before = _spec_with_data(data).fingerprint()
        data.write_bytes(b"another data set")

        assert _spec_with_data(data).fingerprint() != before

    def test_the_same_contents_at_another_path_is_the_same_sweep(self, tmp_path: Path) -> None:
        (tmp_path / "a.npz").write_bytes(b"one data set")
        (tmp_path / "b.npz").write_bytes(b"one data set")

        first = _spec_with_data(tmp_path / "a.npz").fingerprint()
        assert _spec_with_data(tmp_path / "b.npz").fingerprint() == first

    def test_a_change_to_the_code_is_another_sweep(
        self, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        from pacexec._edges.sweep import spec as sweep_spec

        package = tmp_path / "pacexec"
        (package / "_planning").mkdir(parents=True)
        (package / "_planning" / "plan.py").write_text("K = 1\n")
        monkeypatch.setattr(sweep_spec, "_PACKAGE", package)
        sweep_spec.code_digest.cache_clear()
        before = _spec_with_data(None).fingerprint()
        (package / "_planning" / "plan.py").write_text("K = 2\n")
        sweep_spec.code_digest.cache_clear()
        try:
            assert _spec_with_data(None).fingerprint() != before
        finally:
            monkeypatch.undo()
            sweep_spec.code_digest.cache_clear()


def _small_sweep(*options: str | Path) -> list[str | Path]:
    """A small sweep's command line; ``options`` last, so that they win."""
    return ["sweep", TINY, "--p", "0.5", "--samples", "2", "--workers", "1", *options,
            "--strategies", "parallel"]  # fmt: skip


class TestTheStoreIsNeverAnOutput:
    """--csv or --plot onto the store's sweep.json is refused; a store file that is a folder too."""

    def test_the_csv_onto_sweep_json_is_refused_and_the_store_stays_usable(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        store = tmp_path / "D"
        assert cli(capsys, *_small_sweep("--out", store))[0] == 0
        fingerprint = (store / "sweep.json").read_text()

        line = refused(capsys, *_small_sweep("--out", store, "--csv", store / "sweep.json"))
        header = store / "sweep.json"
        assert line == f"--csv: {header} is the store's fingerprint; choose another file"
        assert (store / "sweep.json").read_text() == fingerprint
        assert cli(capsys, *_small_sweep("--out", store))[0] == 0

    @pytest.mark.parametrize("name", ["results.jsonl", "sweep.json"])
    def test_a_store_file_that_is_a_folder_is_one_line(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path, name: str
    ) -> None:
        (tmp_path / "D" / name).mkdir(parents=True)

        line = refused(capsys, *_small_sweep("--out", tmp_path / "D"))
        assert line == (
            f"--out: {tmp_path / 'D' / name} is a folder; expected the store's file (or none)"
        )


class TestAFullDiskDuringASweep:
    """A store that cannot take a finished task: one line, exit 1, the store resumable."""

    def test_it_is_one_line_and_a_resume_completes_the_sweep(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        from pacexec._edges.sweep import command, run_inline

        store = tmp_path / "D"
        results = store / "results.jsonl"
        full = {"after": 1}  # the disk fills up after the first task

        def filling(spec: Any, tasks: Any) -> Any:
            for result in run_inline(spec, tasks):
                yield result
                full["after"] -= 1
                if full["after"] == 0:
                    kept = results.read_bytes()
                    results.unlink()
                    results.symlink_to("/dev/full")  # every write: No space left on device
                    full["kept"] = kept  # type: ignore[assignment]

        monkeypatch.setattr(command, "process_pool_runner", lambda _workers: filling)
        status, out, err = cli(capsys, *_small_sweep("--out", store, "--samples", "3"))

        assert (status, out) == (1, "")
        assert err == (
            f"pacexec sweep: cannot write {results}: No space left on device; the store keeps 1 "
            "finished task: make room and run the same command to resume\n"
        )
        results.unlink()
        results.write_bytes(full["kept"])  # type: ignore[arg-type]
        monkeypatch.undo()
        status, out, _ = cli(capsys, *_small_sweep("--out", store, "--samples", "3"))
        assert status == 0
        assert "(2 run, 1 resumed)" in out


class TestLearnChecksItsOutputFirst:
    """learn --out that cannot be written is refused before any work."""

    @pytest.mark.parametrize(
        ("target", "problem"),
        [
            ("folder", "is a folder, expected a file"),
            ("missing/data.npz", "no such folder"),
        ],
    )
    def test_a_bad_out_is_refused_at_once(
        self,
        capsys: pytest.CaptureFixture[str],
        tmp_path: Path,
        monkeypatch: pytest.MonkeyPatch,
        target: str,
        problem: str,
    ) -> None:
        from pacexec._planning.learning import learn

        (tmp_path / "folder").mkdir()
        monkeypatch.setattr(learn, "learn", lambda *a, **k: pytest.fail("learned first"))
        line = refused(capsys, "learn", "--quick", "--out", tmp_path / target)
        assert line.startswith("--out: ")
        assert problem in line

    def test_the_shipped_data_set_is_refused(
        self, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
    ) -> None:
        from pacexec._planning.learning import learn
        from pacexec._planning.predictor import DataSet, shipped_dataset_path

        # Never learn here: without the check, the shipped data set would be overwritten.
        monkeypatch.setattr(learn, "learn", lambda *a, **k: pytest.fail("learned first"))
        monkeypatch.setattr(DataSet, "save", lambda *a, **k: pytest.fail("saved"))
        line = refused(capsys, "learn", "--quick", "--out", shipped_dataset_path())
        shipped = shipped_dataset_path()
        assert line == f"--out: {shipped} is the shipped data set; choose another file"


class TestTheOptimalReferenceAtTheEdges:
    """A tiny sigma0 has a finite optimum; a huge one and a fine grid are refused in one line."""

    @pytest.mark.parametrize("sigma0", [1e-9, 1e-12, 1e-15, 1e-300])
    def test_a_tiny_sigma0_gives_a_finite_cost_between_its_bounds(self, sigma0: float) -> None:
        from pacexec import World, optimal_plan

        result = optimal_plan(World(sigma0=sigma0))

        assert result.perfect_information_cost <= result.optimal_cost <= result.feasible_cost
        assert result.error_estimate is not None
        assert result.error_estimate < 1e-3

    def test_sigma0_1e_minus_9_is_the_limit_of_narrow_priors(self) -> None:
        from pacexec import World, optimal_plan

        # The forced look (the hallway at once, 60 s, would hide the limit).
        world = World(sigma0=1e-9, detour_now=False)
        assert optimal_plan(world).optimal_cost == pytest.approx(74.4, rel=1e-7)

    def test_a_normal_prior_is_solved_as_before(self) -> None:
        from pacexec import World, optimal_plan

        world = World(detour_now=False)  # the forced look, as recorded before the hallway
        assert optimal_plan(world, estimate_error=False).optimal_cost == pytest.approx(
            70.59430605582246, rel=1e-12
        )

    @pytest.mark.parametrize("call", ["optimal_plan", "solve_optimal"])
    def test_sigma0_1e300_is_a_value_error_through_the_api_not_an_overflow(self, call: str) -> None:
        from pacexec import World
        from pacexec._planning import optimal

        with pytest.raises(ValueError, match=r"belief sigma of at most 1e\+100 m; got 1e\+300"):
            getattr(optimal, call)(World(sigma0=1e300))

    def test_sigma0_1e300_is_one_line(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        path = tmp_path / "wide.yaml"
        path.write_text("world:\n  sigma0: 1.0e300\n")

        assert refused(capsys, "optimal", path).startswith(f"{path}: world")

    def test_a_grid_too_fine_is_refused_before_any_work(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        path = tmp_path / "fine.yaml"
        path.write_text("planner:\n  n_grid: 401\n  n_bins: 1\n")
        began = time.perf_counter()

        line = refused(capsys, "optimal", path)
        assert time.perf_counter() - began < 2.0
        assert line.startswith(f"{path}: planner.n_grid: the optimal reference on 401 grid points")
        assert "(n_grid <= 103 at this resolution)" in line

    @pytest.mark.parametrize("call", ["optimal_plan", "solve_optimal"])
    def test_the_api_refuses_a_solve_beyond_its_bound_before_any_work(self, call: str) -> None:
        from pacexec import PlannerSettings, World
        from pacexec._planning import optimal

        began = time.process_time()
        with pytest.raises(ValueError, match=r"^settings\.n_grid=401 with Resolution\(") as caught:
            getattr(optimal, call)(World(), settings=PlannerSettings(n_grid=401, n_bins=1))

        assert time.process_time() - began < 1.0  # not the 118 s of the solve itself
        for field in ("n_u=97", "n_precision=8", "n_quad=24", "(n_grid <= 103", "max_work"):
            assert field in str(caught.value)

    def test_a_finer_resolution_counts_against_the_bound_too(self) -> None:
        from pacexec import World
        from pacexec._planning.optimal import Resolution, optimal_plan

        with pytest.raises(ValueError, match=r"settings\.n_grid=21 with Resolution\(n_u=769"):
            optimal_plan(World(), resolution=Resolution().scaled(8))

    def test_max_work_lifts_or_tightens_the_bound(self) -> None:
        import math

        from pacexec import PlannerSettings, World
        from pacexec._planning.optimal import optimal_plan, solve_optimal, solve_work

        small = PlannerSettings(n_grid=3)
        with pytest.raises(ValueError, match="expected at most 10"):
            optimal_plan(World(), settings=small, max_work=10.0)
        policy = solve_optimal(World(), settings=small, max_work=math.inf)
        assert solve_work(3, policy.resolution) > 10.0
        assert policy.root_value() == optimal_plan(World(), settings=small).optimal_cost

    def test_a_resumed_sweep_does_not_compute_its_references_again(
        self, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        from pacexec import Scenario
        from pacexec._edges.sweep import SweepSpec, optimal_costs, run, run_inline, run_sweep

        spec = SweepSpec(Scenario.from_yaml(TINY.read_text()), (0.3, 0.7), 1, strategies=("naive",))
        calls: list[list[float]] = []
        compute = optimal_costs

        def counting(scenario: Any, p_values: Any) -> dict[float, float]:
            calls.append(list(p_values))
            return compute(scenario, p_values)

        monkeypatch.setattr(run, "optimal_costs", counting)
        first = run_sweep(spec, out=tmp_path, runner=run_inline)
        again = run_sweep(spec, out=tmp_path, runner=run_inline)

        assert calls == [[0.3, 0.7]]
        assert [pt.optimal_cost for pt in again.points] == [pt.optimal_cost for pt in first.points]


class TestValuesCertainToFaultAreRefusedUpFront:
    """A length, width or speed that the run would refuse mid-mission is refused at once."""

    @pytest.mark.parametrize(
        ("document", "field"),
        [
            ("true_width: 1.0e13", "true_width"),
            ("world: {sigma0: 1.0e300}", "world.sigma0"),
            ("world: {robot_width: 1.0e300}", "world.robot_width"),
            ("world: {x0: -1.0e15, vision_a: 1.0e-27, v_max: 1.0e10}", "world.x0"),
            ("world: {v_max: 1.0e200}", "world.v_max"),
        ],
    )
    def test_it_is_one_line_naming_the_field(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path, document: str, field: str
    ) -> None:
        path = tmp_path / "edge.yaml"
        path.write_text(document + "\n")

        assert refused(capsys, path).startswith(f"{path}: {field}: expected at most")

    def test_the_true_width_option_is_checked_too(self, capsys: pytest.CaptureFixture[str]) -> None:
        line = refused(capsys, TINY, "--true-width", "1e13")
        assert line.startswith("true_width: expected at most 1e+11 m")

    def test_large_but_sane_values_still_run(self) -> None:
        from pacexec import parse_scenario

        parse_scenario("world: {v_max: 1.0e10, sigma0: 1.0e6}\n")


class TestADataSetIsBoundedBeforeItIsRead:
    """A data set that would expand beyond its bound is refused before decompressing; an empty
    one names its file."""

    def test_a_small_file_expanding_to_70_mb_is_refused_at_once(self, tmp_path: Path) -> None:
        import zipfile

        from pacexec import DataSetError
        from pacexec._planning.predictor import DataSet

        bomb = tmp_path / "bomb.npz"
        zeros = bytes(1 << 20)
        with (
            zipfile.ZipFile(bomb, "w", zipfile.ZIP_DEFLATED) as archive,
            archive.open("dc_ub.npy", "w", force_zip64=True) as member,
        ):
            for _ in range(70):
                member.write(zeros)
        assert bomb.stat().st_size < 1_000_000
        began = time.perf_counter()

        with pytest.raises(DataSetError, match=r"bomb\.npz expands to 73,400,320 bytes"):
            DataSet.load(bomb)
        assert time.perf_counter() - began < 0.5

    def test_a_data_set_of_no_nodes_names_its_file(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        import numpy as np

        from pacexec._planning.learning.grid import DEFAULT_GRID
        from pacexec._planning.predictor import DataSet

        empty = tmp_path / "empty.npz"
        DataSet(np.empty(0), np.empty(0), np.empty(0), np.empty(0), DEFAULT_GRID.to_dict()).save(
            empty
        )
        scenario = tmp_path / "s.yaml"
        scenario.write_text(f"planner:\n  data: {empty}\n")

        line = refused(capsys, scenario)
        assert line.startswith(f"{scenario}: planner.data: {empty} holds no nodes")


class TestNumbersAreReadAsYaml12:
    """YAML 1.2 numbers are read as 1.2 says; forms 1.1 reads otherwise are refused, not guessed."""

    @pytest.mark.parametrize("text", ["017", "1:30", "0b1"])
    def test_a_form_read_otherwise_by_yaml_11_is_refused(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path, text: str
    ) -> None:
        path = tmp_path / "s.yaml"
        path.write_text(f"seed: {text}\n")

        line = refused(capsys, path)
        assert line.startswith(f"{path}: line 1, column 7: '{text}' means one number in YAML 1.1")

    @pytest.mark.parametrize(
        ("text", "value"), [("0o17", 15), ("17", 17), ("0x11", 17), ("1_000", 1000)]
    )
    def test_yaml_12_integers_are_read(self, text: str, value: int) -> None:
        from pacexec import parse_scenario

        assert parse_scenario(f"seed: {text}\n").seed == value

    @pytest.mark.parametrize(("text", "value"), [("+.5", 0.5), ("1e-4", 1e-4), (".5", 0.5)])
    def test_yaml_12_floats_are_read(self, text: str, value: float) -> None:
        from pacexec import parse_scenario

        assert parse_scenario(f"world: {{t_obs: {text}}}\n").world.t_obs == value

    def test_a_merge_key_merges_and_own_keys_win(self) -> None:
        from pacexec import parse_scenario

        scenario = parse_scenario("world:\n  <<: {t_obs: 1.0, v_max: 2.0}\n  v_max: 3.0\n")
        assert (scenario.world.t_obs, scenario.world.v_max) == (1.0, 3.0)


class TestAStrictOutputEncoding:
    """With an ASCII stdout, a non-ASCII file name is escaped, not a traceback."""

    def test_the_summary_is_printed_with_the_name_escaped(self, tmp_path: Path) -> None:
        scenario = tmp_path / "sc\u00e9nario.yaml"
        scenario.write_text(TINY.read_text())
        done = subprocess.run(
            [sys.executable, "-m", "pacexec", str(scenario), "--strategy", "naive"],
            capture_output=True,
            env={**ENV, "PYTHONIOENCODING": "ascii"},
            timeout=120,
            check=False,
        )

        assert done.returncode == 0, done.stderr
        assert b"Traceback" not in done.stderr
        assert b"sc\\xe9nario.yaml: strategy naive" in done.stdout


class TestTheCsvColumnsSayWhatTheyHold:
    """The stratified mean, which the table prints, is {s}_stratified_mean; the plain one too."""

    def test_the_stratified_column_is_the_printed_mean(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        import csv

        table = tmp_path / "t.csv"
        argv: list[str | Path] = ["sweep", TINY, "--p", "0.5", "--samples", "12", "--workers", "1",
                "--csv", table,
                "--strategies", "naive"]  # fmt: skip
        status, out, _ = cli(capsys, *argv)
        assert status == 0
        with table.open() as handle:
            [row] = list(csv.DictReader(handle))

        assert "naive_mean" not in row
        assert "naive_cv_mean" not in row
        printed = out.splitlines()[3].split()[2]  # p, optimal, then naive's mean
        assert f"{float(row['naive_stratified_mean']):.2f}" == printed
        assert float(row["naive_plain_mean"]) > 0.0


class TestSmallOnes:
    """--p with inf, two p that print alike, --csv /dev/full, --trace in /proc, the fault line."""

    def test_a_range_to_inf_is_one_line(self, capsys: pytest.CaptureFixture[str]) -> None:
        line = refused(capsys, *_small_sweep("--p", "0.1:inf:0.1"))
        assert line.startswith("--p: expected start:stop:step")

    def test_two_p_values_that_print_alike_are_refused(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        line = refused(capsys, *_small_sweep("--p", "0.1,0.1000000000000001"))
        assert line == (
            "--p: 0.1 and 0.1000000000000001 both print as 0.1; expected p values that differ "
            "in their first 6 digits"
        )

    @pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
    def test_a_csv_on_dev_full_names_the_file(self, capsys: pytest.CaptureFixture[str]) -> None:
        status, _, err = cli(capsys, *_small_sweep("--csv", "/dev/full"))

        assert status == 1
        assert err == (
            "pacexec sweep: cannot write /dev/full: No space left on device; the table is printed\n"
        )

    @pytest.mark.skipif(not Path("/proc/version").exists(), reason="needs /proc")
    def test_a_trace_onto_proc_version_says_the_folder_refuses(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        line = refused(capsys, TINY, "--trace", "/proc/version")
        assert line.startswith("--trace: cannot write /proc/version: /proc takes no new file, ")
        assert "No such file" not in line  # the file exists: the folder refuses a new one

    def test_the_fault_line_lists_a_few_call_numbers_and_the_count(self) -> None:
        from pacexec._edges.fault_cost import _what
        from pacexec._robot.faults import Injection

        injections = [Injection("observe", n, "raise", float(n)) for n in range(1, 203)]
        assert _what(injections) == "observe #1, #2, #3, #4, #5, ... (202 calls) raise"


class TestTheReadmesHelpIsWhatHelpPrints:
    """The README's help block is `pacexec --version && pacexec help` at 100 columns."""

    def test_the_block_is_the_output(
        self, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
    ) -> None:
        import re

        monkeypatch.setenv("COLUMNS", "100")
        readme = (ROOT / "README.md").read_text()
        match = re.search(r"<!-- help-output -->\s*```text\n(.*?)```", readme, re.DOTALL)
        assert match is not None
        assert cli(capsys, "--version")[1] + cli(capsys, "help")[1] == match.group(1)


class TestTheJsonSummarySaysWhatTheTextSays:
    """--json carries the versus-sequential numbers and the fault line; its floats are tidy."""

    def test_versus_and_faults_are_in_the_json(self, capsys: pytest.CaptureFixture[str]) -> None:
        status, out, _ = cli(capsys, ROOT / "scenarios" / "faults.yaml", "--json")
        summary = json.loads(out)

        assert status == 0
        assert summary["faults"].startswith("3 injected (move_to #2 delay; observe #1, #2 raise)")
        assert set(summary["versus_sequential"]) == {"mission_time", "saved"}

    def test_floats_are_at_12_digits_and_no_time_is_below_zero(self) -> None:
        from pacexec._edges.run_summary import tidy as _tidy

        assert _tidy({"p": 0.9499999999999993, "waiting_time": -1e-8, "x": [1 / 3]}) == {
            "p": 0.95,
            "waiting_time": 0.0,
            "x": [0.333333333333],
        }


class TestTheReadmesDataSetFigureIsTheFiles:
    """The README's node count and size of the shipped data set are the file's."""

    def test_the_figure_matches_the_file(self) -> None:
        import re

        from pacexec._planning.predictor import DataSet, shipped_dataset_path

        path = shipped_dataset_path()
        nodes = len(DataSet.load(path))
        # The README points to docs/model.md, whose table states the count (checked against
        # the code by tests/test_docs.py); any figure stated in prose must be the file's too.
        model = (ROOT / "docs" / "model.md").read_text()
        [row] = re.findall(r"\| nodes in the shipped data set \|.*\| `([0-9]+)` \|", model)
        assert int(row) == nodes
        for text in (model, (ROOT / "README.md").read_text()):
            for count, size in re.findall(
                r"\(`pacexec/data/`, ([0-9,]+) nodes, ([0-9]+) KB\)", text
            ):
                assert int(count.replace(",", "")) == nodes
                assert int(size) == round(path.stat().st_size / 1024)


class TestPlannerDataBesideTheScenario:
    """A relative planner.data is found beside the scenario file when the working directory
    has no such file (and the working directory's comes first, as before)."""

    def test_it_is_found_beside_the_file(
        self, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        import shutil

        from pacexec import load_scenario
        from pacexec._planning.predictor import shipped_dataset_path

        folder = tmp_path / "sub"
        folder.mkdir()
        shutil.copy(shipped_dataset_path(), folder / "data.npz")
        (folder / "s.yaml").write_text("planner:\n  data: data.npz\n")
        monkeypatch.chdir(tmp_path)

        assert load_scenario(folder / "s.yaml").planner.data == str(folder / "data.npz")
        shutil.copy(shipped_dataset_path(), tmp_path / "data.npz")
        assert load_scenario(folder / "s.yaml").planner.data == "data.npz"


class TestAChartOfManyMissions:
    """Nine missions (--strategy all) make three rows of three panels, not one row of nine."""

    def test_nine_panels_go_three_a_row(self) -> None:
        pytest.importorskip("matplotlib")
        from pacexec import World
        from pacexec._edges.plot import mission_figure
        from tests.edges.test_plot import mission

        one = mission(1.2)
        fig = mission_figure([one] * 9, World())

        visible = [ax for ax in fig.axes if ax.get_visible()]
        assert len(visible) == 9
        assert len({round(ax.get_position().y0, 3) for ax in visible}) == 3
        width, height = fig.get_size_inches()
        assert width * 110 < 1500  # pixels at the dpi charts are saved with
        assert width / height < 1.2
