"""Whole missions on the shipped 2-D maps, through the one Executive with every strategy.

The planner is scripted (as on the floor world, ``floor_world.py``): what the missions test is
the acting in 2-D, the strict consistency criterion, the world's routes and the robot, not the
planner. Each script narrows an FSS of real candidates of the map to one point, looks there,
and after an "unknown" outcome looks exactly at the gate's entry.
"""

from __future__ import annotations

import asyncio
import math
from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np
import pytest
import shapely

from pacexec import MapRobot, MapWorld, MissionResult, Trace, run
from pacexec._executive import STRATEGIES, Executive
from pacexec._planning.report import CycleReport
from pacexec._planning.scripted import ScriptedPlanner
from tests.maps import candidate_points, shipped_world

XY = tuple[float, float]
MAPS = ("office", "corner")
#: How often [s] a probe reads the robot's position during a mission.
SAMPLE_EVERY = 0.5


class PreparingScriptedPlanner(ScriptedPlanner[XY]):
    """A scripted planner that offers planning while acting and prepares nothing."""

    def preparation(self, episode: object) -> None:
        return None


def report(
    world: MapWorld,
    episode: int,
    cycle: int,
    fss: tuple[XY, ...],
    first: XY,
    *,
    c_exp: float = 0.0,
    hallway: bool = False,
) -> CycleReport[XY]:
    return CycleReport(
        episode=episode, cycle=cycle, origin=world.start_point(), fss=fss,
        p_star=fss[0] if fss else None, min_c_new=50.0 if fss else math.inf,
        c_fp_star=60.0, fp_star_first=first, c_exp_next=c_exp, cycle_time=1.0,
        exhausted=False, fp_star_hallway=hallway,
    )  # fmt: skip


@cache
def script(name: str) -> list[list[CycleReport[XY]]]:
    """Cycle 0: three candidates (the nearest to the entry, one half-way down the list, the
    farthest); cycle 1 drops the farthest; cycle 2 settles on the nearest, a look from there.
    Episodes 2 and 3 (after "unknown"): the exact look at the entry."""
    world = shipped_world(name)
    entry = world.exact_point()
    by_distance = sorted(candidate_points(world), key=lambda c: world.distance(c, entry))
    near, middle, far = by_distance[1], by_distance[len(by_distance) // 2], by_distance[-1]
    exact_look = [report(world, 2, 0, (), entry)]
    return [
        [
            report(world, 1, 0, (near, middle, far), entry, c_exp=4.0),
            report(world, 1, 1, (near, middle), near, c_exp=4.0),
            report(world, 1, 2, (near,), near),
        ],
        exact_look,
        exact_look,
    ]


class MisreadingRobot(MapRobot):
    """A robot whose camera reads every gate 1.2 m wide: it believes the gate passable and
    finds out at the entry."""

    async def observe(self, duration: float) -> float:
        await super().observe(duration)
        return 1.2


@dataclass
class Run:
    world: MapWorld
    robot: MapRobot
    result: MissionResult[XY]
    samples: list[XY]
    events: list[dict[str, Any]]


def mission(
    name: str,
    strategy: str,
    true_width: float,
    scripts: list[list[CycleReport[XY]]] | None = None,
    *,
    robot_kind: type[MapRobot] = MapRobot,
) -> Run:
    world = shipped_world(name)
    robot = robot_kind(world, true_width=true_width, rng=np.random.default_rng(3))
    chosen = STRATEGIES[strategy]
    kind = PreparingScriptedPlanner if chosen.preparing else ScriptedPlanner
    planner = kind([list(s) for s in scripts or script(name)], reports_slices=chosen.slicing)
    trace = Trace.in_memory()
    executive: Executive[XY] = Executive(world, robot, planner, strategy, trace=trace)
    samples: list[XY] = []

    async def probe() -> None:
        while True:
            samples.append(await robot.position())
            await asyncio.sleep(SAMPLE_EVERY)

    async def main() -> MissionResult[XY]:
        probing = asyncio.create_task(probe())
        try:
            return await executive.run()
        finally:
            probing.cancel()

    result = run(main())
    return Run(world, robot, result, samples, trace.sink.events)


def route_length(world: MapWorld, route: str) -> float:
    """The shortest way from the start to the goal by ``route``."""
    end = world.destination("gate" if route == "gate" else "detour")
    return world.distance(world.start_point(), end)


def outside_free_space(world: MapWorld, points: list[XY], *, through_gate: bool) -> list[XY]:
    """The points neither in free space nor (when the robot took the gate) on its crossing."""
    m = world.map2d
    xy = np.asarray(points, dtype=np.float64)
    inside = shapely.covers(m.graph.region, shapely.points(xy))
    if through_gate:
        gate = m.gates[world.gate]
        crossing = shapely.LineString([gate.entry, gate.exit])
        inside |= shapely.distance(crossing, shapely.points(xy)) <= 1e-9
    return [p for p, ok in zip(points, inside, strict=True) if not ok]


@pytest.fixture(scope="module")
def runs() -> dict[tuple[str, str, float], Run]:
    return {
        (name, strategy, width): mission(name, strategy, width)
        for name in MAPS
        for strategy in STRATEGIES
        for width in (0.95, 0.5)
    }


CASES = [(n, s, w) for n in MAPS for s in STRATEGIES for w in (0.95, 0.5)]


class TestEveryStrategyOnTheShippedMaps:
    @pytest.mark.parametrize(("name", "strategy", "width"), CASES)
    def test_the_mission_ends_at_its_routes_destination_by_the_route_the_gate_allows(
        self, runs: dict[tuple[str, str, float], Run], name: str, strategy: str, width: float
    ) -> None:
        done = runs[name, strategy, width]
        result, world = done.result, done.world

        assert result.outcome == "normal"
        assert result.route == ("gate" if width > world.robot_width else "detour")
        assert result.route is not None
        assert world.same_point(result.position, world.destination(result.route))
        assert all(len(e["x"]) == 2 for e in done.events if "x" in e)  # the trace's [x, y]

    @pytest.mark.parametrize(("name", "strategy", "width"), CASES)
    def test_the_robot_never_leaves_free_space(
        self, runs: dict[tuple[str, str, float], Run], name: str, strategy: str, width: float
    ) -> None:
        done = runs[name, strategy, width]
        points = done.samples + [p for _, p in done.result.path]

        assert len(done.samples) > 20
        assert outside_free_space(
            done.world, points, through_gate=done.result.route == "gate"
        ) == []  # fmt: skip

    @pytest.mark.parametrize(("name", "strategy", "width"), CASES)
    def test_no_mission_beats_the_shortest_way_by_its_route_and_the_books_match_the_robot(
        self, runs: dict[tuple[str, str, float], Run], name: str, strategy: str, width: float
    ) -> None:
        done = runs[name, strategy, width]
        result, world = done.result, done.world
        assert result.route is not None
        shortest = route_length(world, result.route)

        assert result.mission_time >= shortest / world.v_max - 1e-9
        assert done.robot.distance >= shortest - 1e-9
        assert result.distance == pytest.approx(done.robot.distance, rel=1e-9)
        assert result.motion_time == pytest.approx(done.robot.moving_time, abs=1e-6)


class TestWhatTheStrictCriterionLetsTheRobotDo:
    def test_round_the_corner_the_papers_robot_drives_while_it_plans(
        self, runs: dict[tuple[str, str, float], Run]
    ) -> None:
        parallel = runs["corner", "parallel", 0.95].result
        sequential = runs["corner", "sequential", 0.95].result

        assert parallel.idle_time < parallel.planning_time
        assert parallel.mission_time < sequential.mission_time

    def test_in_the_office_the_first_cycles_candidates_leave_it_standing(
        self, runs: dict[tuple[str, str, float], Run]
    ) -> None:
        result = runs["office", "parallel", 0.95].result
        first = result.cycle_log[0]

        assert first.target == shipped_world("office").start_point()


class TestTheHallwayWithoutLooking:
    @pytest.mark.parametrize("name", MAPS)
    def test_committing_to_the_hallway_drives_it_to_the_goal_without_a_look(
        self, name: str
    ) -> None:
        world = shipped_world(name)
        r = world.start_point()
        scripts = [[report(world, 1, 0, (), r, hallway=True)]]

        done = mission(name, "parallel", 0.95, scripts)

        assert (done.result.route, done.result.route_reason) == ("detour", "hallway-now")
        assert done.result.observations == ()
        assert done.result.mission_time == pytest.approx(
            1.0 + route_length(world, "detour") / world.v_max, abs=1e-6
        )


class TestAGateFoundTooNarrowAtItsEntry:
    @pytest.mark.parametrize("name", MAPS)
    def test_the_robot_is_stopped_at_the_entry_and_takes_the_hallway_from_there(
        self, name: str
    ) -> None:
        world = shipped_world(name)
        entry = world.exact_point()
        scripts = [[report(world, 1, 0, (), entry)]]  # commit at once: the exact look

        done = mission(name, "parallel", 0.5, scripts, robot_kind=MisreadingRobot)
        result = done.result
        blocked = [e for e in done.events if e["event"] == "blocked"]

        assert (result.route, result.route_reason) == ("detour", "blocked")
        assert [e["x"] for e in blocked] == [list(entry)]
        assert world.same_point(result.position, world.destination("detour"))
        by_the_entry = world.distance(world.start_point(), entry) + world.distance(
            entry, world.destination("detour")
        )
        assert result.distance == pytest.approx(by_the_entry, rel=1e-12)
        assert outside_free_space(world, done.samples, through_gate=False) == []


class TestALookThatFailsEveryTry:
    def test_falls_back_to_the_exact_look_at_the_entry(self) -> None:
        world = shipped_world("corner")
        r = world.start_point()  # the gate is out of sight here: every look fails
        scripts = [[report(world, 1, 0, (), r)]]

        result = mission("corner", "parallel", 0.95, scripts).result

        assert (result.outcome, result.route) == ("normal", "gate")
        assert [o.position for o in result.observations] == [world.exact_point()]
