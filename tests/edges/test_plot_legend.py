"""The Fig. 11 chart says what its marks are, and its labels do not overlap."""

from __future__ import annotations

from itertools import combinations
from pathlib import Path
from typing import Any

import pytest

from pacexec._edges.mission import run_mission_sync
from pacexec._edges.plot import mission_figure
from pacexec._edges.scenario import load_scenario

pytestmark = pytest.mark.slow  # a few seconds each (subprocesses, missions): scheduled first

ROOT = Path(__file__).resolve().parents[2]


def p010_figure() -> Any:
    scenario = load_scenario(ROOT / "scenarios" / "p010.yaml")
    results = [run_mission_sync(scenario, strategy=s) for s in ("parallel", "oracle")]
    figure = mission_figure(results, scenario.world, title="p010")
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(figure).draw()  # type: ignore[no-untyped-call]  # lay the texts out
    return figure


class TestTheChart:
    def test_a_legend_names_the_robot_the_fss_strips_and_the_observations(self) -> None:
        [legend] = p010_figure().legends

        assert [t.get_text() for t in legend.get_texts()] == [
            "robot position",
            "FSS at a planner report (dots: its points)",
            "observation and its outcome",
        ]

    def test_no_two_observation_labels_overlap_on_p010(self) -> None:
        figure = p010_figure()
        renderer = figure.canvas.get_renderer()
        outcomes = {"passable", "impassable", "unknown"}
        for ax in figure.axes:
            labels = [t for t in ax.texts if t.get_text() in outcomes]
            boxes = [t.get_window_extent(renderer) for t in labels]
            # The oracle's panel has two observations from the same point: both labelled.
            assert len(labels) == len({(round(t.xy[0], 6), round(t.xy[1], 6)) for t in labels})
            for a, b in combinations(boxes, 2):
                assert not a.overlaps(b), (ax.get_title(), a, b)
