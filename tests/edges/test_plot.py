"""The Fig. 11 chart and the plot extra."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from pacexec._edges.cli import main
from pacexec._edges.mission import run_mission_sync
from pacexec._edges.plot import (
    PlotExtraMissing,
    plot_missions,
    require_matplotlib,
    require_pyplot,
)
from pacexec._edges.scenario import Scenario
from pacexec._executive import MissionResult
from pacexec._model.world import World
from pacexec.testing import ScriptedPlanner
from tests.support import report

PNG = b"\x89PNG\r\n\x1a\n"


def mission(true_width: float) -> MissionResult:
    def planner(world: World, timing: str, scenario: Scenario) -> ScriptedPlanner:
        return ScriptedPlanner([[report(0, (4.0, 6.0), 10.0, c_exp=2.0), report(1, (), 6.0)], []])

    return run_mission_sync(Scenario(true_width=true_width), strategy="parallel", planner=planner)


class TestPlotMissions:
    """One panel per mission: the robot's path against time, each cycle's FSS as a strip."""

    def test_it_writes_a_png_of_several_missions(self, tmp_path: Path) -> None:
        path = plot_missions([mission(1.2), mission(0.4)], World(), tmp_path / "f.png", title="t")

        assert path.read_bytes()[:8] == PNG

    def test_it_refuses_to_plot_nothing(self, tmp_path: Path) -> None:
        with pytest.raises(ValueError, match="no missions"):
            plot_missions([], World(), tmp_path / "f.png")


class TestPlotExtra:
    """Without matplotlib, charts say how to get it; the rest of pacexec does not need it."""

    def test_a_missing_matplotlib_says_which_extra_to_install(
        self, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
    ) -> None:
        monkeypatch.setitem(sys.modules, "matplotlib", None)

        with pytest.raises(PlotExtraMissing, match=r"pip install 'pacexec\[plot\]'"):
            plot_missions([mission(1.2)], World(), tmp_path / "f.png")
        with pytest.raises(PlotExtraMissing):
            require_pyplot()
        with pytest.raises(PlotExtraMissing):
            require_matplotlib()

    def test_the_cli_turns_it_into_a_one_line_mistake_before_running(
        self, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        monkeypatch.setitem(sys.modules, "matplotlib", None)
        scenario = tmp_path / "s.yaml"
        scenario.write_text("true_width: 1.0\n")

        status = main([str(scenario), "--plot", str(tmp_path / "f.png")])

        err = capsys.readouterr().err
        assert status == 2
        assert err == (
            "pacexec: error: --plot: charts need the plot extra (matplotlib): "
            "pip install 'pacexec[plot]', or from a clone pip install '.[plot]'\n"
        )
        assert not (tmp_path / "f.png").exists()
