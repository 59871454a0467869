"""The command line keeps the usual conventions: --version, help, -v, and saying what it wrote."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from tests.edges.test_cli import ROOT, TINY, cli
from tests.support import one_core_each

FAULTS = str(ROOT / "scenarios" / "faults.yaml")


class TestVersionAndHelp:
    def test_version_prints_the_installed_version(self, capsys: pytest.CaptureFixture[str]) -> None:
        from importlib.metadata import version

        assert cli(capsys, "--version") == (0, f"pacexec {version('pacexec')}\n", "")

    def test_help_is_the_help_not_a_file_name(self, capsys: pytest.CaptureFixture[str]) -> None:
        status, out, err = cli(capsys, "help")

        assert (status, err) == (0, "")
        assert out.startswith("usage: pacexec ")
        assert "pacexec help [COMMAND]" in out

    def test_help_of_a_command_is_its_help(self, capsys: pytest.CaptureFixture[str]) -> None:
        status, out, _ = cli(capsys, "help", "sweep")

        assert status == 0
        assert out.startswith("usage: pacexec sweep ")

    def test_help_of_an_unknown_command_is_a_mistake(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        status, _, err = cli(capsys, "help", "nonsense")

        assert status == 2
        assert err.startswith("pacexec: error: help: expected one of run, help, schema")


class TestSummary:
    def test_one_cycle_is_one_cycle(self, capsys: pytest.CaptureFixture[str]) -> None:
        status, out, _ = cli(capsys, str(ROOT / "scenarios" / "default.yaml"), "--strategy",
                             "sequential")  # fmt: skip

        assert status == 0
        assert re.search(r"planning   [0-9.]+ s in 1 cycle, 1 episode;", out), out

    def test_every_second_of_the_faults_mission_is_accounted_for(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        status, out, _ = cli(capsys, FAULTS, "--strategy", "parallel")
        lines = out.splitlines()

        assert status == 0
        assert lines[4] == (
            "  mission    31.90 s = motion 21.00 + observation 2.00 + idle 8.40 + waiting 0.50"
        )
        # The late second command is the drive through the gate, sent where the robot stands
        # after its look: it waits for it.
        assert lines[7] == (
            "  faults     3 injected (observe #1, #2 raise; move_to #2 delay) cost +0.50 s: "
            "motion +0.00, observation +0.00, idle +0.00, waiting +0.50 (31.40 s without them)"
        )

    def test_faults_that_cost_time_show_where(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        scenario = tmp_path / "hang.yaml"
        # The paper's forced look (detour_now false): in the default world from x0 = 0 the robot
        # would take the hallway at once and never call observe().
        scenario.write_text(
            "world: {detour_now: false}\ntrue_width: 0.9\nexecutive: {call_timeout: 5.0}\n"
            "faults:\n  rules:\n"
            "    - {call: observe, nth: 1, effect: hang}\n"
            "    - {call: move_to, nth: 1, effect: delay, delay: 1.5}\n"
        )
        status, out, _ = cli(capsys, str(scenario), "--strategy", "parallel")
        [mission] = [line for line in out.splitlines() if line.startswith("  mission")]
        [faults] = [line for line in out.splitlines() if line.startswith("  faults")]

        assert status == 0
        numbers = [float(n) for n in re.findall(r"\d+\.\d+", mission)]
        assert numbers[0] == pytest.approx(sum(numbers[1:]))
        # The hung observation waits out its deadline (t_obs + 5 s) and is observed again; the
        # late first command comes while the robot stands planning.
        assert "observe #1 hang" in faults
        assert "cost +8.50 s: motion +0.00, observation +7.00, idle +1.50, waiting +0.00" in faults


class TestOutputs:
    def test_trace_and_plot_say_what_they_wrote(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        trace, chart = tmp_path / "t.jsonl", tmp_path / "c.png"

        status, _, err = cli(capsys, TINY, "--trace", str(trace), "--plot", str(chart))

        assert status == 0
        events = len(trace.read_text().splitlines())
        assert err.splitlines() == [
            f"pacexec: wrote the trace to {trace} ({events} events)",
            f"pacexec: wrote the chart to {chart} (1 mission)",
        ]


class TestVerbose:
    def test_v_streams_one_line_an_event_to_stderr(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        status, out, err = cli(capsys, TINY, "-v", "--strategy", "parallel")
        lines = err.splitlines()

        assert status == 0
        assert out.startswith(f"{TINY}: strategy parallel")  # stdout is the summary alone
        assert lines[0] == (
            "[   0.00 s] x=  0.00  mission: strategy parallel, consistency strict, virtual clock"
        )
        assert lines[2] == (
            "[   0.05 s] x=  0.00  cycle 0: FSS 0.7-0.8 (3 points), p* 0.75, C_FP* 3.57, "
            "min C_new 3.54; case 1 -> head for 0.70"
        )
        assert "[   0.38 s] x=  0.33  commit (case 2-b): observe at 0.75" in lines
        observed = (
            "[   0.90 s] x=  0.75  observation: z=0.950 m -> passable (mu 0.924, sigma 0.060)"
        )
        assert observed in lines
        assert lines[-1] == "[   1.70 s]           end: normal, route gate, mission 1.70 s"

    @one_core_each
    def test_on_the_wall_clock_each_line_comes_as_it_happens(self) -> None:
        """The lines reach a pipe one by one while the mission runs (about 2 s of real time)."""
        proc = subprocess.Popen(
            [sys.executable, "-m", "pacexec", TINY, "--clock", "wall", "-v"],
            cwd=ROOT,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        assert proc.stderr is not None
        first = proc.stderr.readline()
        still_running = proc.poll() is None
        _, rest = proc.communicate(timeout=60)

        # the default strategy, with its own criterion
        assert first.endswith("mission: strategy hiding, consistency expected-gain, wall clock\n")
        assert still_running  # the first line came before the mission ended
        assert proc.returncode == 0
        assert rest.splitlines()[-1].split("]")[1].strip().startswith("end: normal, route gate")
