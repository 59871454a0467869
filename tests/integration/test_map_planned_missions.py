"""Whole missions on the 2-D maps with the real planners: the corridor's planner, unchanged.

``AnytimePlanner`` and ``SlicedPlanner`` plan on a map through its candidate space, and the
one ``Executive`` acts on their reports with every strategy. On the corridor drawn in 2-D the
plans are the corridor's (``tests/planning/test_plan_on_a_map.py``), and so are an episode's
reports, cycle for cycle and slice for slice, but for what the next cycle costs. Two things
differ on purpose (docs/model.md, section 8): a node on a map may look next at *every*
candidate, so an expansion costs K x |candidates| evaluations where the corridor's costs
K x (the points ahead), and the commitment criterion, which weighs that cost, may commit
sooner; and nothing is behind the robot on a map, so an episode after an "unknown" outcome
keeps every candidate, where the corridor drops the ones behind.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pytest

from pacexec import (
    AnytimePlanner,
    MapRobot,
    MapWorld,
    MissionResult,
    PlannerSettings,
    SlicedPlanner,
    World,
    run,
)
from pacexec._executive import STRATEGIES, Executive, with_consistency
from pacexec._model.belief import Belief
from tests.maps import shipped_map

XY = tuple[float, float]


def planner_for(strategy: str, world: Any) -> Any:
    chosen = STRATEGIES[strategy]
    timing = chosen.planner_timing
    settings = PlannerSettings() if timing is None else PlannerSettings(timing=timing)
    return (SlicedPlanner if chosen.slicing else AnytimePlanner)(world, settings=settings)


def on_the_map(
    name: str, strategy: str, width: float, detour_now: bool, seed: int = 3
) -> MissionResult[XY]:
    world = MapWorld(shipped_map(name), detour_now=detour_now)
    robot = MapRobot(world, true_width=width, rng=np.random.default_rng(seed))
    planner = planner_for(strategy, world)
    executive: Executive[XY] = Executive(world, robot, planner, strategy)
    return run(executive.run())


async def first_reports(planner: Any, origin: Any, prior: Belief, count: int) -> list[Any]:
    episode = planner.episode(origin, prior)
    reports = []
    async for report in episode:
        reports.append(report)
        if len(reports) == count:
            break
    return reports


class TestTheCorridorDrawnIn2D:
    @pytest.mark.parametrize("sliced", [False, True])
    @pytest.mark.parametrize("detour_now", [False, True])
    def test_its_reports_are_the_corridors_but_a_cycle_is_dearer(
        self, sliced: bool, detour_now: bool
    ) -> None:
        kind = SlicedPlanner if sliced else AnytimePlanner
        line_world = World(p_passable=0.4, detour_now=detour_now)
        map_world = MapWorld(shipped_map("corridor2d"), detour_now=detour_now)
        line = run(first_reports(kind(line_world), 0.0, line_world.prior, 6))
        drawn = run(first_reports(kind(map_world), (0.0, 0.0), map_world.prior, 6))
        assert len(drawn) == len(line) >= 1
        for a, b in zip(line, drawn, strict=True):
            assert b.fss == tuple((x, 0.0) for x in a.fss)
            assert b.fp_star_first == (a.fp_star_first, 0.0)
            assert b.p_star == (None if a.p_star is None else (a.p_star, 0.0))
            assert (b.c_fp_star, b.min_c_new, b.fp_star_hallway) == (
                a.c_fp_star,
                a.min_c_new,
                a.fp_star_hallway,
            )
            # A node on a map may look next at every candidate (docs/model.md, section 8),
            # not only at those ahead: the same plans cost more evaluations.
            assert b.c_exp_next >= a.c_exp_next
        dearer = [b.c_exp_next > a.c_exp_next for a, b in zip(line, drawn, strict=True)]
        if sliced or detour_now:
            # slices of cycle 0 cost K evaluations a candidate in both worlds; with the
            # hallway allowed the corridor takes it at once (nothing more to plan)
            assert not any(dearer)
        else:
            assert any(dearer)


class TestTheOffice:
    @pytest.mark.parametrize("strategy", ["sequential", "parallel", "hiding"])
    @pytest.mark.parametrize(("width", "route"), [(0.55, "detour"), (0.95, "gate")])
    def test_forced_to_look_the_robot_looks_and_takes_the_route_the_gate_allows(
        self, strategy: str, width: float, route: str
    ) -> None:
        result = on_the_map("office", strategy, width, detour_now=False)
        assert result.outcome == "normal"
        assert result.route == route
        assert len(result.observations) >= 1
        world = MapWorld(shipped_map("office"))
        assert result.route is not None
        assert result.position == world.destination(result.route)

    @pytest.mark.parametrize("seed", [0, 1, 2])
    @pytest.mark.parametrize("width", [0.55, 0.95])
    def test_hiding_planning_behind_acting_beats_standing_while_planning(
        self, width: float, seed: int
    ) -> None:
        sequential = on_the_map("office", "sequential", width, False, seed)
        hiding = on_the_map("office", "hiding", width, False, seed)
        assert hiding.route == sequential.route
        assert hiding.mission_time < sequential.mission_time

    def test_a_bounded_regret_lets_the_robot_drive_while_it_plans_and_stand_less(self) -> None:
        # regret relaxes the strict criterion (hiding's own, expected gain, ignores it)
        strict = with_consistency(STRATEGIES["hiding"], "strict")
        relaxed = dataclasses.replace(strict, name="hiding-regret-2", regret=2.0)
        world = MapWorld(shipped_map("office"), detour_now=False)
        idle = {}
        for strategy in (strict, relaxed):
            idle[strategy.name] = 0.0
            for seed in range(3):
                robot = MapRobot(world, true_width=0.95, rng=np.random.default_rng(seed))
                planner = SlicedPlanner(world)
                result = run(Executive(world, robot, planner, strategy).run())
                assert (result.outcome, result.route) == ("normal", "gate")
                idle[strategy.name] += result.idle_time
        assert idle["hiding-regret-2"] < idle["hiding"]

    def test_with_the_hallway_allowed_the_robot_takes_it_without_looking(self) -> None:
        result = on_the_map("office", "hiding", 0.95, detour_now=True)
        assert result.route == "detour"
        assert result.observations == ()
        assert result.route_reason == "hallway-now"
