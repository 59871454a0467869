"""The corridor drawn in 2-D acts as the corridor: the same scripted missions, one on the 1-D
World with its SimulatedRobot and one on corridor2d's MapWorld with a MapRobot, make the same
decisions at the same instants, look from the same points with the same noise, and end by the
same route at the same time (docs/model.md, section 8's last paragraph)."""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np
import pytest

from pacexec import MapRobot, MissionResult, SimulatedRobot, World, run
from pacexec._executive import STRATEGIES, Executive
from pacexec._planning.report import CycleReport
from pacexec._planning.scripted import ScriptedPlanner, cycle_report
from tests.maps import shipped_world

XY = tuple[float, float]
CORRIDOR = World(p_passable=0.4)  # corridor2d's gate: p_passable 0.4, sigma0 0.2
MAP = shipped_world("corridor2d")
#: How closely [s, m] the two worlds agree: their distances are summed in different orders.
CLOSE = 1e-9


class Preparing(ScriptedPlanner[Any]):
    """A scripted planner that offers planning while acting and prepares nothing."""

    def preparation(self, episode: object) -> None:
        return None


def line_script() -> list[list[CycleReport[float]]]:
    """Cycle 0: points 4, 6 and 8 m on; cycle 1 drops 4; cycle 2 settles on 6; after an
    "unknown" outcome the exact look at x*."""
    exact = [cycle_report(0, (), 10.0, episode=2)]
    return [
        [
            cycle_report(0, (4.0, 6.0, 8.0), 10.0, c_exp_next=4.0),
            cycle_report(1, (6.0, 8.0), 6.0, c_exp_next=4.0),
            cycle_report(2, (6.0,), 6.0),
        ],
        exact,
        exact,
    ]


def on_the_map(item: CycleReport[float]) -> CycleReport[XY]:
    def pair(x: float) -> XY:
        return (x, 0.0)

    return CycleReport(
        episode=item.episode, cycle=item.cycle, origin=pair(item.origin),
        fss=tuple(pair(x) for x in item.fss),
        p_star=None if item.p_star is None else pair(item.p_star),
        min_c_new=item.min_c_new, c_fp_star=item.c_fp_star,
        fp_star_first=pair(item.fp_star_first), c_exp_next=item.c_exp_next,
        cycle_time=item.cycle_time, exhausted=item.exhausted,
        fp_star_hallway=item.fp_star_hallway,
    )  # fmt: skip


def drawn(x: float | None) -> XY | None:
    """A point of the line as corridor2d draws it."""
    return None if x is None else (x, 0.0)


def flat(points: Iterable[XY | None]) -> list[float]:
    """The coordinates of ``points`` in a row (NaN, NaN for None), for one approximate
    comparison."""
    return [v for p in points for v in ((math.nan, math.nan) if p is None else p)]


def missions(strategy: str, width: float) -> tuple[MissionResult[float], MissionResult[XY]]:
    chosen = STRATEGIES[strategy]
    kind = Preparing if chosen.preparing else ScriptedPlanner
    script = line_script()
    line_robot = SimulatedRobot(CORRIDOR, true_width=width, rng=np.random.default_rng(5))
    line = Executive(CORRIDOR, line_robot, kind(script, reports_slices=chosen.slicing), strategy)
    map_script = [[on_the_map(item) for item in episode] for episode in script]
    map_robot = MapRobot(MAP, true_width=width, rng=np.random.default_rng(5))
    on_map: Executive[XY] = Executive(
        MAP, map_robot, kind(map_script, reports_slices=chosen.slicing), strategy
    )
    return run(line.run()), run(on_map.run())


class TestTheCorridorDrawnIn2DActsAsTheCorridor:
    @pytest.mark.parametrize("width", [0.95, 0.5])
    @pytest.mark.parametrize("strategy", list(STRATEGIES))
    def test_the_same_script_gives_the_same_mission(self, strategy: str, width: float) -> None:
        line, on_map = missions(strategy, width)

        assert (on_map.outcome, on_map.route, on_map.route_reason) == (
            line.outcome, line.route, line.route_reason,
        )  # fmt: skip
        assert on_map.mission_time == pytest.approx(line.mission_time, abs=CLOSE)
        assert on_map.idle_time == pytest.approx(line.idle_time, abs=CLOSE)
        assert on_map.distance == pytest.approx(line.distance, abs=CLOSE)
        assert [c.case for c in on_map.cycle_log] == [c.case for c in line.cycle_log]
        assert [c.time for c in on_map.cycle_log] == pytest.approx(
            [c.time for c in line.cycle_log], abs=CLOSE
        )
        assert flat(c.target for c in on_map.cycle_log) == pytest.approx(
            flat(drawn(c.target) for c in line.cycle_log), abs=CLOSE, nan_ok=True
        )
        assert [o.classification for o in on_map.observations] == [
            o.classification for o in line.observations
        ]
        assert flat(o.position for o in on_map.observations) == pytest.approx(
            flat(drawn(o.position) for o in line.observations), abs=CLOSE
        )
        assert [o.measurement for o in on_map.observations] == pytest.approx(
            [o.measurement for o in line.observations], abs=CLOSE
        )
