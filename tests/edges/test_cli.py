"""The command line: summaries, JSON, traces, charts, subcommands and exit statuses."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

from pacexec._edges import mission
from pacexec._edges.cli import main
from pacexec._edges.scenario import Scenario
from pacexec._edges.trace import read_trace
from pacexec._executive import STRATEGIES
from pacexec._model import World
from pacexec._planning import Planner
from pacexec.testing import ScriptedPlanner
from tests.support import decisions, one_core_each, report

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = str(ROOT / "scenarios" / "default.yaml")
TINY = str(ROOT / "scenarios" / "tiny.yaml")

SUMMARY_KEYS = {
    "scenario",
    "consistency",
    "heading_reversals",
    "search_path",
    "search_shortest",
    "search_path_ratio",
    "strategy",
    "clock",
    "seed",
    "true_width",
    "outcome",
    "cause",
    "mission_time",
    "planning_time",
    "idle_time",
    "motion_time",
    "observation_time",
    "waiting_time",
    "distance",
    "position",
    "cycles",
    "episodes",
    "observations",
    "route",
    "route_reason",
}


def cli(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    status = main(list(argv))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


class TestRun:
    """`pacexec SCENARIO` runs one mission and says what happened."""

    def test_it_prints_a_short_human_summary(self, capsys: pytest.CaptureFixture[str]) -> None:
        status, out, err = cli(capsys, TINY)

        assert (status, err) == (0, "")
        lines = out.splitlines()
        assert lines[0] == (
            f"{TINY}: strategy hiding, consistency expected-gain, virtual clock, seed 0"
        )
        assert lines[1] == "  true gate width 0.900 m (given; passable for a 0.7 m robot)"
        assert [line.split()[0] for line in lines[2:]] == [
            "observed",
            "route",
            "mission",
            "planning",
            "dithering",
            "versus",
        ]
        assert lines[-1].startswith("  versus     sequential takes ")
        assert lines[-1].endswith(" s on the same world: hiding saved 0.04 s")

    def test_json_gives_the_whole_summary(self, capsys: pytest.CaptureFixture[str]) -> None:
        status, out, _ = cli(capsys, DEFAULT, "--json", "--strategy", "sequential")
        summary = json.loads(out)

        assert status == 0
        assert set(summary) == SUMMARY_KEYS
        assert (summary["strategy"], summary["clock"], summary["outcome"]) == (
            "sequential",
            "virtual",
            "normal",
        )
        assert set(summary["observations"][0]) == {
            "position",
            "time",
            "measurement",
            "classification",
            "mu",
            "sigma",
        }
        total = summary["motion_time"] + summary["observation_time"] + summary["idle_time"]
        assert summary["mission_time"] == pytest.approx(total)

    def test_consistency_names_the_criterion_in_the_summary(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        status, out, _ = cli(capsys, DEFAULT, "--consistency", "strict")
        _, json_out, _ = cli(capsys, DEFAULT, "--consistency", "strict", "--json")
        _, own, _ = cli(capsys, DEFAULT)
        _, sequential, _ = cli(capsys, DEFAULT, "--strategy", "sequential")

        assert status == 0
        assert out.splitlines()[0].endswith(
            "strategy hiding, consistency strict, virtual clock, seed 0"
        )
        assert "mission    25.15 s" in out  # hiding's own, expected gain, takes 24.35 s
        assert "mission    24.35 s" in own
        assert "consistency expected-gain," in own.splitlines()[0]
        assert json.loads(json_out)["consistency"] == "strict"
        assert "consistency" not in sequential.splitlines()[0]  # it stands by design

    def test_all_runs_every_strategy_and_json_lists_them(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        status, out, _ = cli(capsys, DEFAULT, "--strategy", "all", "--json")

        assert status == 0
        assert [s["strategy"] for s in json.loads(out)] == list(STRATEGIES)

    def test_all_prints_a_table_by_default(self, capsys: pytest.CaptureFixture[str]) -> None:
        status, out, _ = cli(capsys, TINY, "--strategy", "all")

        assert status == 0
        assert out.splitlines()[2] == (
            "  consistency strict (parallel, oracle); "
            "expected-gain (hiding, sliced, prepared, sliced-nearest)"
        )
        assert out.splitlines()[3].split() == [
            "strategy",
            "mission",
            "planning",
            "idle",
            "distance",
            "cycles",
            "route",
            "observed",
        ]
        assert [line.split()[0] for line in out.splitlines()[4:]] == list(STRATEGIES)

    def test_seed_and_true_width_override_the_scenario(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        _, out, _ = cli(capsys, DEFAULT, "--json", "--seed", "3", "--true-width", "0.5")
        summary = json.loads(out)

        assert (summary["seed"], summary["true_width"], summary["route"]) == (3, 0.5, "detour")

    def test_trace_writes_json_lines_bound_to_each_strategy(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        path = tmp_path / "t.jsonl"
        status, _, _ = cli(capsys, TINY, "--strategy", "all", "--trace", str(path))
        events = read_trace(path)

        assert status == 0
        ends = [e for e in events if e["event"] == "end"]
        assert [e["strategy"] for e in ends] == list(STRATEGIES)
        assert all("strategy" in e and "t" in e for e in events)

    def test_the_same_run_gives_the_same_trace_bytes(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        a, b = tmp_path / "a.jsonl", tmp_path / "b.jsonl"
        cli(capsys, DEFAULT, "--trace", str(a))
        cli(capsys, DEFAULT, "--trace", str(b))

        assert a.read_bytes() == b.read_bytes()

    @pytest.mark.slow
    def test_plot_draws_the_chart(self, capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
        path = tmp_path / "fig11.png"
        status, _, _ = cli(capsys, TINY, "--strategy", "all", "--plot", str(path))

        assert status == 0
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


class TestMistakes:
    """A user's mistake: exit 2 with one line naming the field, no traceback."""

    @pytest.mark.parametrize(
        ("argv", "message"),
        [
            (["nope.yaml"], "pacexec: error: nope.yaml: no such file"),
            ([DEFAULT, "--true-width", "-1"], "pacexec: error: true_width: Input should be"),
            ([DEFAULT, "--true-width", "wide"], "pacexec: error: argument --true-width: invalid"),
            (
                [DEFAULT, "--seed", "-1"],
                "pacexec: error: seed: Input should be greater than or equal to 0, got -1",
            ),
            ([DEFAULT, "--strategy", "hasty"], "pacexec: error: argument --strategy: invalid"),
            ([DEFAULT, "--colour"], "pacexec: error: unrecognized arguments: --colour"),
            ([], "pacexec: error: the following arguments are required: SCENARIO"),
            (["optimal"], "pacexec: error: the following arguments are required: SCENARIO"),
            (["learn"], "pacexec: error: the following arguments are required: --out"),
        ],
    )
    def test_it_exits_2_with_one_line(
        self, capsys: pytest.CaptureFixture[str], argv: list[str], message: str
    ) -> None:
        status, out, err = cli(capsys, *argv)

        assert (status, out) == (2, "")
        assert err.startswith(message)
        assert err.count("\n") == 1
        assert "Traceback" not in err

    def test_a_bad_scenario_file_names_the_field(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        bad = tmp_path / "bad.yaml"
        bad.write_text("world:\n  v_max: fast\n")
        status, _, err = cli(capsys, str(bad))

        assert status == 2
        assert err == (
            f"pacexec: error: {bad}: world.v_max: Input should be a valid number, got 'fast'\n"
        )

    def test_a_yaml_error_says_the_line(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        bad = tmp_path / "bad.yaml"
        bad.write_text("seed: 1\nworld: [\n")
        status, _, err = cli(capsys, str(bad))

        assert status == 2
        assert err.startswith(f"pacexec: error: {bad}: line 3, column 1: ")

    def test_an_unwritable_trace_is_a_mistake(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        status, _, err = cli(capsys, TINY, "--trace", str(tmp_path / "no" / "such" / "t.jsonl"))

        assert status == 2
        assert err == f"pacexec: error: --trace: no such folder: {tmp_path / 'no' / 'such'}\n"


class TestExitStatus:
    """1 for a mission that failed or a bug, 130 for Ctrl-C."""

    def test_a_mission_that_ends_in_a_fault_exits_1_with_its_cause(
        self, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
    ) -> None:
        def broken(world: World, timing: str, scenario: Scenario) -> Planner:
            return ScriptedPlanner([[report(0, (5.0,), 10.0, c_exp=1.0)]], fail=ValueError("bug"))

        monkeypatch.setattr(mission, "anytime_planner", broken)
        status, out, _ = cli(capsys, TINY, "--strategy", "parallel")

        assert status == 1
        assert "  outcome    fault: PlannerError: the planner raised ValueError: bug" in out

    def test_a_bug_exits_1_with_its_traceback(
        self, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
    ) -> None:
        def broken(*args: Any) -> Planner:
            raise ZeroDivisionError("oops")

        monkeypatch.setattr(mission, "anytime_planner", broken)
        status, _, err = cli(capsys, TINY, "--strategy", "parallel")

        assert status == 1
        assert "Traceback" in err
        assert err.endswith("pacexec: internal error (the traceback above)\n")

    @pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
    @one_core_each
    def test_ctrl_c_exits_130_with_a_summary_so_far(self, tmp_path: Path) -> None:
        trace = tmp_path / "t.jsonl"
        proc = subprocess.Popen(
            [sys.executable, "-m", "pacexec", DEFAULT, "--clock", "wall", "--trace", str(trace)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            cwd=ROOT,
            env={**os.environ, "PYTHONPATH": str(ROOT)},
        )
        deadline = time.monotonic() + 30.0
        # The trace is written beside its path until it is whole (then renamed onto it).
        while sum(t.read_text().count("\n") for t in tmp_path.glob(".t.jsonl.*.tmp")) < 2:
            assert time.monotonic() < deadline, "the mission did not start"
            assert proc.poll() is None, proc.communicate()
            time.sleep(0.05)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30.0)

        assert proc.returncode == 130
        assert "  outcome    cancelled: the mission was cancelled" in out
        assert err.strip().splitlines()[-1] == "pacexec: interrupted"
        assert read_trace(trace)[-1]["outcome"] == "cancelled"
        # The robot was told to stop, and answered, before the trace ended.
        assert read_trace(trace)[-2]["event"] == "stop"
        assert read_trace(trace)[-2]["reason"] == "cancelled"


class TestSubcommands:
    """schema, optimal, learn and --help."""

    def test_help_lists_the_options_and_the_other_commands(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        status, out, _ = cli(capsys, "--help")

        assert status == 0
        for word in ("--strategy", "--clock", "--json", "--trace", "--plot", "schema", "learn"):
            assert word in out

    def test_schema_prints_the_json_schema(self, capsys: pytest.CaptureFixture[str]) -> None:
        status, out, _ = cli(capsys, "schema")

        assert status == 0
        assert json.loads(out)["title"] == "Scenario"

    def test_optimal_prints_the_optimal_cost_and_first_observation(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        status, out, _ = cli(capsys, "optimal", DEFAULT)
        result = json.loads(out)

        assert status == 0
        assert result["optimal_cost"] > 0.0
        assert 0.0 <= result["first_observation"] <= 10.0

    def test_learn_refuses_an_out_that_is_no_data_sets_name_before_any_work(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        scenario = tmp_path / "default.yaml"
        scenario.write_text("seed: 1\n", encoding="utf-8")
        status, _, err = cli(capsys, "learn", "--out", str(scenario), "--quick", "--workers", "1")

        assert status == 2
        assert "--out: expected a file name ending in .npz" in err
        assert scenario.read_text(encoding="utf-8") == "seed: 1\n"  # untouched

    def test_learn_writes_a_data_set(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        out = tmp_path / "data.npz"
        status, _, err = cli(capsys, "learn", "--out", str(out), "--quick", "--workers", "1")

        assert status == 0
        assert out.stat().st_size > 0
        assert "learn: wrote" in err

    def test_python_dash_m_pacexec_runs_the_cli(self) -> None:
        proc = subprocess.run(
            [sys.executable, "-m", "pacexec", "schema"],
            capture_output=True,
            text=True,
            cwd=ROOT,
            env={**os.environ, "PYTHONPATH": str(ROOT)},
            check=False,
        )

        assert proc.returncode == 0
        assert json.loads(proc.stdout)["title"] == "Scenario"


@one_core_each
class TestWallClock:
    """`--clock wall` makes the virtual clock's decisions, in the same order."""

    def test_the_traces_decision_events_match(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        virtual, wall = tmp_path / "v.jsonl", tmp_path / "w.jsonl"
        assert main([TINY, "--trace", str(virtual)]) == 0
        assert main([TINY, "--clock", "wall", "--trace", str(wall)]) == 0

        assert decisions(read_trace(wall)) == decisions(read_trace(virtual))
        assert read_trace(wall)[0]["clock"] == "wall"
        capsys.readouterr()
