"""Every file in examples/ runs as its docstring says: output and exit status."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from tests.support import one_core_each

pytestmark = pytest.mark.slow  # a few seconds each (subprocesses, missions): scheduled first

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"


def run_example(*argv: str, timeout: float = 60.0) -> subprocess.CompletedProcess[str]:
    """``python examples/ARGV...`` from the repository's root, as a user would run it."""
    return subprocess.run(
        [sys.executable, *argv],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        timeout=timeout,
        check=False,
    )


def test_every_example_is_run_here() -> None:
    names = {path.name for path in EXAMPLES.glob("*.py")}

    assert names == {
        "tcp_robot.py",
        "robot_app.py",
        "test_my_robot.py",
        "skeleton_robot.py",
        "fit_vision.py",
    }


class TestSkeletonRobot:
    """The guide's smallest robot of one's own (docs/robot.md) runs a whole mission."""

    def test_it_completes_a_mission_with_every_second_accounted_for(self) -> None:
        proc = run_example("examples/skeleton_robot.py")

        assert (proc.returncode, proc.stderr) == (0, "")
        assert proc.stdout.splitlines() == [
            "mission normal: route gate in 8.80 s (motion 4.70, observation 2.00, idle 2.10, "
            "waiting 0.00) on the virtual clock",
            "  looked from x=2.05 m: 0.904 m, passable",
        ]


class TestFitVision:
    """The guide's worked fit of the noise model recovers the synthetic camera."""

    def test_the_fit_finds_the_synthetic_truth_within_its_errors(self) -> None:
        proc = run_example("examples/fit_vision.py")
        lines = proc.stdout.splitlines()

        assert (proc.returncode, proc.stderr) == (0, "")
        assert lines[0] == "vision_errors.csv: 175 looks from 7 distances"
        a, a_se = (float(v) for v in re.findall(r"[0-9.]+", lines[1])[:2])
        n, n_se = (float(v) for v in re.findall(r"[0-9.]+", lines[2])[:2])
        assert abs(a - 0.01) < 3 * a_se
        assert abs(n - 2.0) < 3 * n_se

    def test_its_world_lines_are_a_valid_scenario(self) -> None:
        import pacexec

        out = run_example("examples/fit_vision.py").stdout
        world = pacexec.parse_scenario(out.split("as a scenario's world section:\n")[1]).world

        assert (world.vision_a, world.t_obs) == (0.01088, 2.0)

    def test_the_shipped_table_is_what_make_data_writes(self, tmp_path: Path) -> None:
        proc = run_example("examples/fit_vision.py", "--make-data", str(tmp_path / "v.csv"))

        assert proc.returncode == 0
        assert (tmp_path / "v.csv").read_bytes() == (EXAMPLES / "vision_errors.csv").read_bytes()


@one_core_each
class TestTcpRobot:
    """A user's robot class over a real TCP connection, on the wall clock."""

    def test_a_mission_over_tcp_reaches_the_destination(self) -> None:
        proc = run_example("examples/tcp_robot.py")
        lines = proc.stdout.splitlines()

        assert (proc.returncode, proc.stderr) == (0, "")
        assert lines[0].startswith("client: connected to the robot server on 127.0.0.1:")
        events = [line.split()[2] for line in lines if line.startswith("  ")]
        assert events[:2] == ["mission", "episode"]
        assert events[-3:] == ["retarget", "arrival", "end"]
        assert {"cycle", "commit", "observation", "route"} <= set(events)
        assert "server: client gone, robot stopped at x=1.550" in lines
        assert "outcome normal" in lines
        assert lines[-1].startswith("route gate, ")

    def test_a_dropped_connection_is_a_fault_and_the_server_stops_the_robot(self) -> None:
        proc = run_example("examples/tcp_robot.py", "--drop-after", "9")
        lines = proc.stdout.splitlines()

        assert (proc.returncode, proc.stderr) == (1, "")
        assert "server: dropping the connection at request 10" in lines
        assert any(line.startswith("server: client gone, robot stopped at x=") for line in lines)
        assert [line.split()[2] for line in lines if line.startswith("  ")][-2:] == [
            "stop-failed",
            "end",
        ]
        assert lines[-2] == (
            "outcome fault: MotionError: robot.move_to() raised ConnectionResetError: the robot "
            "server closed the connection"
        )


class TestRobotApp:
    """A mission next to telemetry and a watchdog, on either clock."""

    @one_core_each
    @pytest.mark.parametrize("clock", ["virtual", "wall"])
    def test_the_mission_finishes_on_either_clock(self, clock: str) -> None:
        proc = run_example("examples/robot_app.py", "--clock", clock)
        lines = proc.stdout.splitlines()

        assert (proc.returncode, proc.stderr) == (0, "")
        assert lines[0] == "mission: normal"
        # On the wall clock the instants jitter; the decisions do not.
        summary = re.fullmatch(
            rf"  {clock} clock, (\d+\.\d\d) s, route gate, 1 cycle \(2-b\)", lines[1]
        )
        assert summary is not None, lines[1]
        # 0.6x s on the virtual clock. On the wall clock the planner's cycles may overrun their
        # modelled cost on a busy machine: up to 0.25 s later, the slack of test_mission's
        # wall test.
        late = 0.0 if clock == "virtual" else 0.25
        assert 0.6 <= float(summary.group(1)) < 0.7 + late
        assert lines[2].startswith("telemetry: ")
        assert lines[3] == "trace: 11 events, the last two: arrival, end"

    def test_on_the_virtual_clock_the_output_is_the_same_every_run(self) -> None:
        first = run_example("examples/robot_app.py").stdout
        second = run_example("examples/robot_app.py").stdout

        assert first == second
        assert "telemetry: 13 samples, x from 0.50 to 1.50 m" in first

    def test_the_watchdog_cancels_an_overrunning_mission(self) -> None:
        proc = run_example("examples/robot_app.py", "--budget", "0.5")

        assert (proc.returncode, proc.stderr) == (2, "")
        assert proc.stdout.splitlines()[0] == (
            "mission: cancelled (watchdog: the mission overran its budget of 0.5 s)"
        )
        assert proc.stdout.splitlines()[-1].endswith("the last two: stop (reason cancelled), end")


class TestUserTests:
    """A user's pytest tests of their own code on the virtual clock pass."""

    def test_they_pass(self) -> None:
        # -n 0: in one process, as a user's own run (the repository's addopts spread the suite).
        proc = run_example(
            "-m", "pytest", "examples/test_my_robot.py", "-q", "-p", "no:cacheprovider", "-n", "0"
        )

        assert proc.returncode == 0, proc.stdout + proc.stderr
        assert "7 passed" in proc.stdout
