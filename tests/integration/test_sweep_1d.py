"""A small sweep of the corridor gives the recorded CSV, character for character."""

from __future__ import annotations

from pathlib import Path

import pytest

from pacexec._edges.cli import main

ROOT = Path(__file__).resolve().parents[2]
RECORDED = Path(__file__).resolve().parent / "sweep_1d" / "default_p02_p06_n4.csv"
#: The command that wrote RECORDED (the optimal reference is the only slow part).
ARGV = [
    "sweep", str(ROOT / "scenarios" / "default.yaml"), "--p", "0.2,0.6", "--samples", "4",
    "--seed", "3", "--workers", "1",
    "--strategies", "parallel", "sequential", "hiding", "sliced", "prepared",
]  # fmt: skip


class TestASmallSweep:
    @pytest.mark.slow
    def test_gives_the_recorded_csv(
        self, tmp_path: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        out = tmp_path / "sweep.csv"

        status = main([*ARGV, "--csv", str(out)])

        capsys.readouterr()
        assert status == 0
        assert out.read_text(encoding="utf-8") == RECORDED.read_text(encoding="utf-8")
