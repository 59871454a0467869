"""Issue 12's hostile inputs and faults: nothing lost, nothing hangs, every failure one line.

Each class pins one case of the issue (its number in the class docstring). The command line
runs in-process except where a process must be killed.
"""

from __future__ import annotations

import asyncio
import importlib.util
import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Awaitable, Callable
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

from pacexec import ScenarioError, parse_scenario
from pacexec._edges.cli import main
from pacexec._edges.outputs import AtomicOutput
from tests.support import one_core_each

ROOT = Path(__file__).resolve().parents[2]
TINY = ROOT / "scenarios" / "tiny.yaml"


def sweep(scenario: Path, *options: str | Path) -> list[str | Path]:
    """A small sweep's command line (the scenario first: --strategies takes a list)."""
    small = ["--samples", "2", "--workers", "1", "--strategies", "parallel"]
    return ["sweep", scenario, *options, *small]


def cli(capsys: pytest.CaptureFixture[str], *argv: str | Path) -> tuple[int, str, str]:
    status = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def refused(capsys: pytest.CaptureFixture[str], *argv: str | Path) -> str:
    """The one line of a mistake: exit 2, nothing on stdout, no traceback."""
    status, out, err = cli(capsys, *argv)
    assert (status, out) == (2, "")
    assert err.count("\n") == 1, err
    assert err.startswith("pacexec: error: ")
    return err.removeprefix("pacexec: error: ").rstrip("\n")


def refused_fast(capsys: pytest.CaptureFixture[str], folder: Path, text: str) -> tuple[Path, str]:
    """A scenario of ``text``, refused in one line within a second; its path and the line."""
    path = folder / "scenario.yaml"
    path.write_text(text)
    began = time.perf_counter()
    line = refused(capsys, path)
    assert time.perf_counter() - began < 1.0
    return path, line


@pytest.fixture
def mine(tmp_path: Path) -> Path:
    path = tmp_path / "mine.yaml"
    path.write_text(TINY.read_text())
    return path


class TestAnOutputIsNeverAnInput:
    """3: an output path that is the scenario (or a link to it) is refused; writes are atomic."""

    def test_the_trace_onto_the_scenario_is_refused(
        self, capsys: pytest.CaptureFixture[str], mine: Path
    ) -> None:
        before = mine.read_text()
        line = refused(capsys, mine, "--trace", mine)
        assert line == f"--trace: {mine} is the scenario; choose another file"
        assert mine.read_text() == before

    @pytest.mark.parametrize("link", [os.symlink, os.link], ids=["symlink", "hard-link"])
    def test_a_link_to_the_scenario_is_the_scenario(
        self,
        capsys: pytest.CaptureFixture[str],
        mine: Path,
        link: Callable[[Path, Path], None],
    ) -> None:
        other = mine.with_name("other.jsonl")
        link(mine, other)
        assert refused(capsys, mine, "--trace", other) == (
            f"--trace: {other} is the scenario; choose another file"
        )

    def test_a_sweeps_csv_onto_the_scenario_is_refused(
        self, capsys: pytest.CaptureFixture[str], mine: Path
    ) -> None:
        before = mine.read_text()
        line = refused(capsys, *sweep(mine, "--p", "0.5", "--csv", mine))
        assert line == f"--csv: {mine} is the scenario; choose another file"
        assert mine.read_text() == before

    def test_the_chart_onto_the_trace_is_refused(
        self, capsys: pytest.CaptureFixture[str], mine: Path
    ) -> None:
        out = mine.with_name("t.png")
        line = refused(capsys, mine, "--trace", out, "--plot", out)
        assert line == f"--plot: {out} is the --trace file; choose another file"

    def test_a_failed_write_leaves_the_old_file_and_no_temporary_one(self, tmp_path: Path) -> None:
        path = tmp_path / "table.csv"
        path.write_text("old\n")

        def interrupted() -> None:
            with AtomicOutput(path) as handle:
                handle.write("half a new tab")
                raise RuntimeError

        with pytest.raises(RuntimeError):
            interrupted()
        assert path.read_text() == "old\n"
        assert [p.name for p in tmp_path.iterdir()] == ["table.csv"]

    def test_a_whole_write_replaces_the_file_with_the_usual_mode(self, tmp_path: Path) -> None:
        path = tmp_path / "table.csv"
        with AtomicOutput(path) as handle:
            handle.write("new\n")
        assert path.read_text() == "new\n"
        umask = os.umask(0)
        os.umask(umask)
        assert path.stat().st_mode & 0o777 == 0o666 & ~umask


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
class TestATraceThatCannotBeWritten:
    """4: a failed trace write is one line after the summary, and exit status 1."""

    def test_dev_full_gives_the_summary_one_line_and_exit_1(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        status, out, err = cli(capsys, TINY, "--trace", "/dev/full")
        assert status == 1
        assert "  mission    " in out
        assert err == (
            "pacexec: --trace: cannot write /dev/full: No space left on device; the mission ran"
            " (its summary is printed)\n"
        )


class TestOutputsAreCheckedFirst:
    """9: every output path and format is checked before the first mission or task."""

    @pytest.mark.parametrize(
        ("option", "value", "problem"),
        [
            ("--plot", "x.xyz", "expected a file name ending in .png, .pdf, .svg, .svgz, .eps, "
             ".ps, .jpg, .jpeg, .tif, .tiff, .webp; got '.xyz'"),
            ("--plot", "chart", "expected a file name ending in .png, .pdf, .svg, .svgz, .eps, "
             ".ps, .jpg, .jpeg, .tif, .tiff, .webp; got no suffix"),
            ("--plot", "/tmp", "/tmp is a folder, expected a file"),
            ("--trace", "/no/such/folder/t.jsonl", "no such folder: /no/such/folder"),
        ],
    )  # fmt: skip
    def test_a_run_refuses_a_bad_output_before_it_starts(
        self, capsys: pytest.CaptureFixture[str], option: str, value: str, problem: str
    ) -> None:
        assert refused(capsys, TINY, option, value) == f"{option}: {problem}"
        assert not Path("/tmp.png").exists() or option != "--plot"

    @pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs /proc")
    def test_a_sweep_refuses_a_csv_in_proc_before_any_task(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        line = refused(capsys, *sweep(TINY, "--p", "0.5", "--csv", "/proc/x.csv"))
        assert line.startswith("--csv: cannot write /proc/x.csv: /proc takes no new file, ")

    def test_a_sweep_refuses_a_chart_it_cannot_draw_before_any_task(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        line = refused(capsys, *sweep(TINY, "--p", "0.5", "--plot", tmp_path / "f.xyz"))
        assert line.startswith("--plot: expected a file name ending in .png, ")


class TestEchoedValuesAreShort:
    """6: an error line quotes the start of a long value, never all of it."""

    def test_a_long_string_is_cut_to_an_excerpt(self) -> None:
        with pytest.raises(ScenarioError) as caught:
            parse_scenario(f"world: {{x0: '{'x' * 90_000}'}}\n")
        message = str(caught.value)
        assert message.startswith("world.x0: Input should be a valid number, got 'xxxx")
        assert message.endswith("... (90,002 characters)")
        assert len(message) < 200

    def test_a_long_key_is_cut_too(self) -> None:
        with pytest.raises(ScenarioError) as caught:
            parse_scenario(f"{'k' * 50_000}: 1\n")
        assert len(str(caught.value)) < 400

    def test_a_huge_document_is_refused_by_its_size(self) -> None:
        with pytest.raises(
            ScenarioError, match=r"^5,000,009 characters; expected at most 100,000$"
        ):
            parse_scenario(f"seed: '{'1' * 5_000_000}'\n")

    def test_no_error_line_is_longer_than_a_thousand_characters(self) -> None:
        assert len(str(ScenarioError("f", "x" * 10_000))) <= 1100


class TestAliasBombs:
    """7: aliases that expand to a billion values are refused fast, before anything is built."""

    BOMB = "".join(
        [f"a0: &a0 [{', '.join(['1'] * 9)}]\n"]
        + [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]\n" for i in range(1, 9)]
        + ["seed: *a8\n"]
    )

    def test_a_471_byte_bomb_is_refused_in_a_fraction_of_a_second(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        path, line = refused_fast(capsys, tmp_path, self.BOMB)
        assert line == (
            f"{path}: line 5, column 5: the document holds more than 10,000 values once its "
            "aliases are expanded; expected at most 10,000"
        )

    def test_a_few_aliases_are_fine(self) -> None:
        world = parse_scenario("world: {v_max: &same 0.6, sigma0: *same}\n").world
        assert (world.v_max, world.sigma0) == (0.6, 0.6)


class TestDeepAndUnhashable:
    """8: deep nesting and unhashable keys are one line, exit 2."""

    @pytest.mark.parametrize(
        ("text", "problem"),
        [
            pytest.param("world: " + "[" * 300 + "]" * 300 + "\n",
                         "line 1, column 27: nested deeper than 20 levels; expected at most 20",
                         id="300-deep"),
            pytest.param("world: " + "[" * 49_000 + "]" * 49_000 + "\n",
                         "line 1, column 27: nested deeper than 20 levels; expected at most 20",
                         id="49000-deep"),
            pytest.param("[1, 2]: 3\n", "line 1, column 1: expected a name as a key, got a list",
                         id="list-key"),
            pytest.param("world: {{a: 1}: 3}\n", "line 1, column 9: expected a name as a key, "
                         "got a dict", id="mapping-key"),
        ],
    )  # fmt: skip
    def test_it_is_one_line_and_exit_2(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path, text: str, problem: str
    ) -> None:
        path = tmp_path / "bad.yaml"
        path.write_text(text)
        assert refused(capsys, path) == f"{path}: {problem}"


class TestTheTaskCountIsBounded:
    """10: a sweep of more than MAX_TASKS tasks is refused before any is made."""

    def test_a_tiny_step_is_refused(self, capsys: pytest.CaptureFixture[str]) -> None:
        line = refused(capsys, *sweep(TINY, "--p", "0.1:0.9:1e-12"))
        assert line == (
            "--p: '0.1:0.9:1e-12' gives 8e+11 p values; expected at most 100,000 tasks in all "
            "(a larger step)"
        )

    def test_a_billion_samples_are_refused(self, capsys: pytest.CaptureFixture[str]) -> None:
        argv = ["sweep", str(TINY), "--samples", "1000000000", "--p", "0.2,0.4"]
        assert refused(capsys, *argv) == (
            "--samples: 2 p values x 1,000,000,000 worlds = 2,000,000,000 tasks; expected at "
            "most 100,000 (fewer samples or p values)"
        )


class TestAHugeWorld:
    """11: a planner whose first refinement would run for long is refused, with its cost."""

    def test_1024_bins_on_1000_points_is_refused_with_its_predicted_cost(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        path, line = refused_fast(capsys, tmp_path, "planner: {n_bins: 1024, n_grid: 1000}\n")
        assert line == (
            f"{path}: planner: n_bins 1024 and n_grid 1000 make a first refinement cycle of "
            "K (n_grid (n_grid + 1) / 2 - 1) = 5.13e+08 evaluations (at about 5 us each, "
            "2.56e+03 s "
            "of real computation); expected at most 2e+06 (fewer bins or grid points)"
        )

    def test_the_shipped_settings_are_far_below_the_limit(self) -> None:
        from pacexec._planning.settings import MAX_EVALUATIONS, PlannerSettings

        assert PlannerSettings().first_refinement() == 8 * (21 * 22 // 2 - 1) < MAX_EVALUATIONS


def _children(parent: int) -> set[int]:
    """Live processes whose parent is ``parent`` (Linux /proc)."""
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
class TestOrphanedWorkers:
    """12: after kill -9 of a sweep, its pool workers and the resource tracker exit."""

    def test_workers_exit_within_seconds_of_their_parents_death(self, tmp_path: Path) -> None:
        argv = [sys.executable, "-m", "pacexec", "sweep", str(TINY), "--p", "0.5"]
        parent = subprocess.Popen(
            [*argv, "--samples", "200", "--workers", "2", "--out", str(tmp_path / "D")],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        try:
            deadline = time.monotonic() + 30.0
            while len(children := _children(parent.pid)) < 3 and time.monotonic() < deadline:
                time.sleep(0.1)  # two workers and the resource tracker
            assert len(children) >= 3
            while not (tmp_path / "D" / "results.jsonl").exists():
                time.sleep(0.1)  # the workers are at work
        finally:
            parent.send_signal(signal.SIGKILL)
            parent.wait()
        deadline = time.monotonic() + 5.0
        while any(_alive(pid) for pid in children) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert [pid for pid in children if _alive(pid)] == []


def _tcp_example() -> ModuleType:
    spec = importlib.util.spec_from_file_location("tcp_robot", ROOT / "examples" / "tcp_robot.py")
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


TCP = _tcp_example()


async def _with_fake_server(
    reply: Callable[[dict[str, Any]], bytes], client: Callable[[Any], Awaitable[Any]]
) -> Any:
    """Run ``client(TcpRobot)`` against a server that answers each request with ``reply``."""

    async def serve(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        while line := await reader.readline():
            writer.write(reply(json.loads(line)))
            await writer.drain()
        writer.close()

    server = await asyncio.start_server(serve, "127.0.0.1", 0)
    port = server.sockets[0].getsockname()[1]
    try:
        async with await TCP.TcpRobot.connect("127.0.0.1", port) as robot:
            return await client(robot)
    finally:
        server.close()
        await server.wait_closed()


class TestTheTcpExample:
    """13: bad replies fail each call at once, saying why; bad requests are rejected cleanly."""

    def test_a_reply_that_is_not_an_object_breaks_the_link_at_once(self) -> None:
        async def calls(robot: Any) -> list[str]:
            said = []
            for _ in range(2):
                try:
                    await asyncio.wait_for(robot.position(), 5.0)
                except ConnectionResetError as exc:
                    said.append(str(exc))
            return said

        began = time.monotonic()
        said = asyncio.run(_with_fake_server(lambda _r: b"[1, 2]\n", calls))
        assert time.monotonic() - began < 2.0
        assert (
            said
            == [
                "the link to the robot broke: the robot server sent not a JSON object: b'[1, 2]\\n'"
            ]
            * 2
        )

    def test_a_nan_reply_is_not_a_number(self) -> None:
        def nan(request: dict[str, Any]) -> bytes:
            return f'{{"id": {request["id"]}, "eta_in": NaN, "x": Infinity}}\n'.encode()

        async def calls(robot: Any) -> list[str]:
            said = []
            for call in (robot.move_to(1.0, 1.0), robot.position()):
                try:
                    await call
                except ValueError as exc:
                    said.append(str(exc))
            return said

        assert asyncio.run(_with_fake_server(nan, calls)) == [
            "expected a finite number as 'eta_in', got nan",
            "expected a finite number as 'x', got inf",
        ]

    def test_the_server_rejects_bad_requests_and_goes_on(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        async def session() -> list[Any]:
            async with TCP.RobotServer(TCP.WORLD, true_width=0.9, seed=0, drop_after=None) as s:
                reader, writer = await asyncio.open_connection("127.0.0.1", s.port)
                replies = []
                lines = [b"garbage\n", b"[1]\n", b'{"id": 1, "op": "move", "target": NaN, '
                         b'"speed": 1}\n', b'{"id": 2, "op": "position"}\n']  # fmt: skip
                for line in lines:
                    writer.write(line)
                    replies.append(json.loads(await reader.readline()))
                writer.close()
                await writer.wait_closed()
                return replies

        loop_errors: list[Any] = []

        async def main() -> list[Any]:
            asyncio.get_running_loop().set_exception_handler(lambda _l, c: loop_errors.append(c))
            return await session()

        replies = asyncio.run(main())
        assert replies == [
            {"id": None, "error": "not JSON (Expecting value: line 1 column 1 (char 0)): "
             "b'garbage\\n'"},
            {"id": None, "error": "not a JSON object: b'[1]\\n'"},
            {"id": 1, "error": "ValueError: expected a finite number as 'target', got nan"},
            {"id": 2, "x": TCP.WORLD.x0},  # not moved: where it starts
        ]  # fmt: skip
        assert loop_errors == []
        assert "server: rejected a request: not a JSON object: b'[1]\\n'" in capsys.readouterr().out
