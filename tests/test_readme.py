"""The README's commands and examples are tests: what it shows is what pacexec does."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text()


def block_after(marker: str) -> str:
    """The first fenced block after ``<!-- marker -->``."""
    match = re.search(rf"<!-- {marker} -->\s*```[a-z]*\n(.*?)```", README, re.DOTALL)
    assert match is not None, f"no fenced block after <!-- {marker} --> in README.md"
    return match.group(1)


def python_blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", README, re.DOTALL)


class TestQuickStart:
    def test_has_exactly_two_commands_one_runs_the_default_scenario_one_the_tests(self) -> None:
        quick_start = README.split("## Quick start", 1)[1].split("\n## ", 1)[0]
        commands = re.findall(r"```sh\n(.*?)```", quick_start, re.DOTALL)
        assert len(commands) == 2
        run, test = (c.strip() for c in commands)
        assert run.endswith("python -m pacexec scenarios/default.yaml")
        assert "pytest" in test
        assert [run, test] == [
            block_after("quickstart-run").strip(),
            block_after("quickstart-test").strip(),
        ]

    def test_ci_runs_the_readme_test_command(self) -> None:
        ci = (ROOT / ".ci" / "run").read_text()
        assert "quickstart-test" in ci

    @pytest.mark.slow
    def test_sample_output_is_what_the_default_scenario_prints(self) -> None:
        done = subprocess.run(
            [sys.executable, "-m", "pacexec", "scenarios/default.yaml"],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=120,
            check=False,
        )
        assert done.returncode == 0, done.stderr
        assert done.stdout == block_after("sample-output")


class TestPythonExamples:
    @pytest.mark.parametrize("source", python_blocks())
    def test_runs(self, source: str) -> None:
        done = subprocess.run(
            [sys.executable, "-c", source],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=120,
            check=False,
        )
        assert done.returncode == 0, done.stderr
