"""The seam: a world whose points are pairs runs whole missions through the same Executive."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from pacexec import MissionResult, Trace, run
from pacexec._executive import STRATEGIES, Executive, assess
from pacexec._planning.report import CycleReport
from pacexec._planning.scripted import ScriptedPlanner

from .floor_world import XY, FloorRobot, FloorWorld

WORLD = FloorWorld()
ON_THE_RAY_NEAR: XY = (4.0, 3.0)  # on the straight path from the start to the exact point
ON_THE_RAY_FAR: XY = (6.0, 4.5)
OFF_THE_RAY: XY = (2.0, 5.0)


def report(
    cycle: int, fss: tuple[XY, ...], first: XY, *, c_exp: float = 0.0, p_star: XY | None = None
) -> CycleReport[XY]:
    return CycleReport(
        episode=1, cycle=cycle, origin=WORLD.start, fss=fss,
        p_star=p_star if p_star is not None else (fss[0] if fss else None),
        min_c_new=50.0 if fss else math.inf, c_fp_star=60.0, fp_star_first=first,
        c_exp_next=c_exp, cycle_time=1.0, exhausted=False,
    )  # fmt: skip


#: Cycle 0 keeps a candidate off the straight path (out of order); cycle 1 drops it, so the
#: robot may drive towards the nearest point on the ray; cycle 2 settles on the far one.
SCRIPT = [
    report(0, (ON_THE_RAY_FAR, OFF_THE_RAY, ON_THE_RAY_NEAR), WORLD.exact, c_exp=4.0),
    report(1, (ON_THE_RAY_FAR, ON_THE_RAY_NEAR), ON_THE_RAY_FAR, c_exp=4.0),
    report(2, (ON_THE_RAY_FAR,), ON_THE_RAY_FAR),
]


class PreparingScriptedPlanner(ScriptedPlanner[XY]):
    """A scripted planner that offers planning while acting and prepares nothing."""

    def preparation(self, episode: object) -> None:
        return None


def mission(strategy: str, true_width: float = 0.95) -> tuple[MissionResult[XY], list[Any]]:
    trace = Trace.in_memory()
    robot = FloorRobot(WORLD, true_width=true_width, rng=np.random.default_rng(3))
    chosen = STRATEGIES[strategy]
    kind = PreparingScriptedPlanner if chosen.preparing else ScriptedPlanner
    planner = kind([list(SCRIPT)], reports_slices=chosen.slicing)
    executive: Executive[XY] = Executive(WORLD, robot, planner, strategy, trace=trace)
    result = run(executive.run())
    return result, trace.sink.events


class TestTheStrictCriterionOnAFloor:
    def test_a_candidate_off_the_straight_path_keeps_the_robot_where_it_is(self) -> None:
        view = assess(SCRIPT[0], WORLD.start, WORLD)

        assert view.target_min == WORLD.start
        assert view.d_to_min == 0.0

    def test_candidates_on_one_ray_let_the_robot_drive_to_the_nearest(self) -> None:
        view = assess(SCRIPT[1], WORLD.start, WORLD)

        assert view.target_min == pytest.approx(ON_THE_RAY_NEAR)
        assert view.d_to_min == pytest.approx(5.0)


class TestWholeMissionsOnAFloor:
    @pytest.mark.parametrize("strategy", list(STRATEGIES))
    def test_every_strategy_ends_its_mission_at_the_gates_goal_with_points_as_pairs(
        self, strategy: str
    ) -> None:
        result, events = mission(strategy)

        assert (result.outcome, result.route) == ("normal", "gate")
        assert result.position == pytest.approx(WORLD.gate_goal)
        assert all(len(e["x"]) == 2 for e in events if "x" in e)
        assert result.distance >= WORLD.distance(WORLD.start, WORLD.gate_goal) - 1e-9

    def test_the_papers_strategy_stands_then_drives_along_the_ray_then_looks_from_p_star(
        self,
    ) -> None:
        result, events = mission("parallel")

        cycles = [(e["cycle"], e["case"], e["target"]) for e in events if e["event"] == "cycle"]
        [look] = [e for e in events if e["event"] == "observation"]
        assert cycles[0] == (0, "2-a", list(WORLD.start))
        assert cycles[1][:2] == (1, "1")  # D_all 2 m <= D_to_min 5 m
        assert cycles[1][2] == pytest.approx(list(ON_THE_RAY_NEAR))
        assert look["x"] == pytest.approx(list(ON_THE_RAY_FAR))
        assert [o.position for o in result.observations] == [pytest.approx(ON_THE_RAY_FAR)]

    def test_a_narrow_gate_seen_as_impassable_takes_the_hallway(self) -> None:
        result, _ = mission("sequential", true_width=0.3)

        assert (result.outcome, result.route) == ("normal", "detour")
        assert result.position == pytest.approx(WORLD.hallway_goal)
