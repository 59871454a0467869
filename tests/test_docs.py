"""What the README and docs/robot.md show beyond the quick start is what pacexec does.

The README's embedding example prints what its output block says and type-checks under
``mypy --strict`` without the pydantic plugin; the installed ``pacexec`` command runs as the
README shows; docs/robot.md's code runs and its sample output is the fit example's.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.test_readme import README, block_after, python_blocks

ROOT = Path(__file__).resolve().parent.parent
GUIDE = (ROOT / "docs" / "robot.md").read_text()


def run_python(source: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", source], cwd=ROOT, capture_output=True, text=True, timeout=120,
        check=False,
    )  # fmt: skip


def embedding_example() -> str:
    [source] = [b for b in python_blocks() if "pacexec.Executive(" in b]
    return source


class TestTheReadme:
    def test_the_embedding_example_prints_its_output_block(self) -> None:
        done = run_python(embedding_example())

        assert (done.returncode, done.stderr) == (0, "")
        assert done.stdout == block_after("embedding-output")

    def test_the_installed_command_runs_as_shown(self) -> None:
        command = block_after("installed-command").strip()
        assert command == ".venv/bin/pacexec --version && .venv/bin/pacexec help"
        installed = shutil.which("pacexec", path=str(Path(sys.executable).parent))
        assert installed is not None, "the pacexec command is not installed beside python"

        version = subprocess.run(
            [installed, "--version"], capture_output=True, text=True, check=True
        )
        helped = subprocess.run([installed, "help"], capture_output=True, text=True, check=True)

        assert version.stdout.startswith("pacexec 0.")
        assert helped.stdout.startswith("usage: pacexec ")

    @pytest.mark.parametrize(
        ("marker", "argv", "stream"),
        [
            ("verbose-output", ["scenarios/default.yaml", "-v"], "stderr"),
            ("faults-output", ["scenarios/faults.yaml"], "stdout"),
        ],
    )
    def test_its_output_excerpts_are_real_output(
        self, marker: str, argv: list[str], stream: str
    ) -> None:
        done = subprocess.run(
            [sys.executable, "-m", "pacexec", *argv], cwd=ROOT, capture_output=True, text=True,
            check=True,
        )  # fmt: skip

        printed = getattr(done, stream).splitlines()
        for line in block_after(marker).splitlines():
            assert line in printed

    def test_it_installs_extras_from_the_clone_not_an_index(self) -> None:
        assert "pip install '.[plot]'" in README
        assert "pip install 'pacexec[plot]'" not in README

    @pytest.mark.slow
    def test_user_code_type_checks_without_the_pydantic_plugin(self, tmp_path: Path) -> None:
        """``mypy --strict`` on the README's Python, with a config of the user's: no plugin."""
        for i, source in enumerate(python_blocks()):
            (tmp_path / f"example_{i}.py").write_text(source)
        (tmp_path / "mypy.ini").write_text("[mypy]\nstrict = True\n")
        done = subprocess.run(
            [sys.executable, "-m", "mypy", "--config-file", "mypy.ini", "--cache-dir",
             str(tmp_path / "cache"), "."],
            cwd=tmp_path, capture_output=True, text=True, timeout=180, check=False,
        )  # fmt: skip

        assert done.returncode == 0, done.stdout + done.stderr


class TestTheRobotGuide:
    def test_the_readme_links_it(self) -> None:
        assert "(docs/robot.md)" in README

    def test_its_python_runs(self) -> None:
        for source in re.findall(r"```python\n(.*?)```", GUIDE, re.DOTALL):
            done = run_python(source)
            assert done.returncode == 0, done.stderr

    def test_its_sample_output_is_what_the_fit_example_prints(self) -> None:
        [shown] = re.findall(r"```text\n(vision_errors.csv.*?)```", GUIDE, re.DOTALL)
        done = subprocess.run(
            [sys.executable, "examples/fit_vision.py"], cwd=ROOT, capture_output=True, text=True,
            check=False,
        )  # fmt: skip

        assert done.stdout == shown

    def test_it_names_every_coroutine_of_the_robot_protocol_with_its_signature(self) -> None:
        for signature in (
            "async def position(self) -> float",
            "async def move_to(self, target: float, speed: float) -> float",
            "async def stop(self) -> float",
            "async def arrived(self) -> float",
            "async def observe(self, duration: float) -> float",
        ):
            assert signature in GUIDE
