"""The Fig. 11 chart says what its marks are, and its labels, panels and strips stay apart."""

from __future__ import annotations

import itertools
from itertools import combinations
from pathlib import Path
from typing import Any

import pytest

from pacexec._edges.mission import run_mission_sync
from pacexec._edges.plot import commit_points, mission_figure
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
            "commit (an episode's last report)",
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


def strips(ax: Any) -> list[tuple[float, float]]:
    """(bottom, top) in time of each FSS strip of a panel (its fill_between patches)."""
    out = []
    for collection in ax.collections:
        for path in collection.get_paths():
            times = path.vertices[:, 1]
            out.append((float(times.min()), float(times.max())))
    return sorted(out)


class TestReadableCharts:
    """(The grid of nine panels: test_rough_edges.TestAChartOfManyMissions.)"""

    def test_hidings_reports_a_fraction_of_a_second_apart_are_strips_that_never_merge(
        self,
    ) -> None:
        scenario = load_scenario(ROOT / "scenarios" / "tiny.yaml")
        result = run_mission_sync(scenario, strategy="hiding")
        [ax] = [a for a in mission_figure([result], scenario.world).axes if a.get_visible()]

        drawn = strips(ax)
        times = sorted({r.time for r in result.cycle_log if r.fss})
        assert len(times) >= 10
        assert min(b - a for a, b in itertools.pairwise(times)) < 0.05
        assert len(drawn) == sum(1 for r in result.cycle_log if r.fss)
        # Each strip ends before the next report's begins (reports at one instant share a row).
        for (bottom, top), (next_bottom, _) in itertools.pairwise(drawn):
            if next_bottom > bottom:
                assert top < next_bottom

    def test_a_diamond_marks_each_commitment_at_its_episodes_last_report(self) -> None:
        scenario = load_scenario(ROOT / "scenarios" / "p010.yaml")
        result = run_mission_sync(scenario, strategy="parallel")
        [ax] = [a for a in mission_figure([result], scenario.world).axes if a.get_visible()]

        [marker] = [line for line in ax.get_lines() if line.get_gid() == "commit"]
        shown = list(zip(marker.get_xdata(), marker.get_ydata(), strict=True))
        assert result.episodes >= 2
        assert len(shown) == result.episodes
        last = {r.episode: (r.position, r.time) for r in result.cycle_log}
        assert shown == commit_points(result) == [last[e] for e in sorted(last)]
        # Each commitment comes before the look it chose.
        for (_, committed), look in zip(shown, result.observations, strict=True):
            assert committed <= look.time
