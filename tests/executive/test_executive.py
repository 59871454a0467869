"""The executive (model page §5): every case of the scheduler, strategies, faults, invariants.

Most tests drive the executive with a scripted planner (a test double that replays given
reports, charging each report's ``cycle_time`` to the virtual clock) and a simulated robot in
the default world (v_max 0.5 m/s, t_obs 2 s, x* 10, gate 10.5, l_after 5, l_detour 30), and
assert the whole trace.
"""

from __future__ import annotations

import asyncio
import math
from collections.abc import AsyncIterator
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pacexec._clock import run
from pacexec._edges.trace import MemorySink, Trace
from pacexec._executive import (
    STRATEGIES,
    STRATEGY_NAMES,
    CycleView,
    Executive,
    MissionResult,
    Strategy,
    Verdict,
    assess,
    get_strategy,
    paper_commitment,
    stand_still,
    towards_target_min,
)
from pacexec._model import Belief, World, classify
from pacexec._planning import CycleReport, Planner, PlannerSettings, PlanningEpisode
from pacexec._robot import SimulatedRobot
from pacexec.testing import ScriptedEpisode, ScriptedPlanner
from tests.support import WORLD, E, Flight, check_invariants, report

INF = math.inf


def fly(
    scripts: list[list[CycleReport]],
    *,
    strategy: str | Strategy = "parallel",
    true_width: float = 0.8,
    seed: int = 0,
    world: World = WORLD,
    planner: Planner | None = None,
    robot: Any = None,
    call_timeout: float | None = 5.0,
) -> Flight:
    """Run a mission with a scripted planner on the virtual clock."""
    trace = Trace.in_memory()
    scripted = ScriptedPlanner(scripts)
    sim = SimulatedRobot(world, true_width=true_width, rng=np.random.default_rng(seed))

    async def main() -> MissionResult:
        executive = Executive(
            world,
            sim if robot is None else robot,
            scripted if planner is None else planner,
            strategy,
            trace=trace,
            call_timeout=call_timeout,
        )
        return await executive.run()

    result = run(main())
    assert isinstance(trace.sink, MemorySink)
    return Flight(result, trace.sink.events, scripted, sim)


def skeleton(events: list[dict[str, Any]]) -> list[tuple[Any, ...]]:
    """The decisions of a trace: (event, case or route or reason)."""
    return [(e["event"], e.get("case") or e.get("route") or e.get("reason")) for e in events]


class FixedEyeRobot(SimulatedRobot):
    """A simulated robot whose camera always measures ``seen`` (to fool the executive)."""

    def __init__(self, world: World, *, true_width: float, seen: float) -> None:
        super().__init__(world, true_width=true_width, rng=np.random.default_rng(0))
        self.seen = seen

    async def observe(self, duration: float) -> float:
        await super().observe(duration)
        return self.seen


# fmt: off
class TestScheduler:
    """Each case of §5, as the whole trace of a scripted mission."""

    def test_an_empty_fss_commits_at_once_and_executes_the_incumbent(self) -> None:
        flight = fly([[report(0, (), 10.0, cycle_time=0.5, c_fp=45.0)]])

        assert flight.events == [
        E("mission", consistency="strict",
          t=0.0, x=0.0, clock="virtual", seed=None, strategy="parallel",
            true_width=None),
        E("episode", t=0.0, episode=1, x=0.0, mu=0.6493305794, sigma=0.2),
        E("cycle", t=0.5, episode=1, cycle=0, x=0.0, c_exp=0.0, c_fp_star=45.0,
            case="commit-at-once", commit=True, cycle_time=0.5, d_all=0.0, d_to_min=10.0,
            exhausted=False, fp_star_first=10.0, fp_star_hallway=False, fss=[], min_c_new=None,
            origin=0.0, p_star=None,
            penalty=0.0, target=None, target_min=10.0),
        E("commit", t=0.5, episode=1, cycle=0, x=0.0, c_fp_star=45.0, case="commit-at-once",
            fp_star_first=10.0, observe_at=10.0, hallway=False),
        E("retarget", t=0.5, x=0.0, eta=20.5, reason="observe", speed=0.5, target=10.0),
        E("arrival", t=20.5, x=10.0, target=10.0),
        E("observation", t=22.5, x=10.0, classification="passable", mu=0.8, s=0.0, sigma=0.0,
            z=0.8),
        E("route", t=22.5, reason="passable", route="gate"),
        E("retarget", t=22.5, x=10.0, eta=33.5, reason="gate", speed=0.5, target=15.5),
        E("arrival", t=33.5, x=15.5, target=15.5),
        E("end", consistency="strict",
          t=33.5, cause=None, clock="virtual", cycles=1, distance=15.5, episodes=1,
            idle_time=0.5, mission_time=33.5, motion_time=31.0, observation_time=2.0,
            outcome="normal", planning_time=0.5, position=15.5, route="gate",
            route_reason="passable", seed=None,
            strategy="parallel", true_width=None, waiting_time=0.0),
        ]

    def test_case_1_heads_for_target_min_while_planning_goes_on(self) -> None:
        flight = fly([[
            report(0, (5.0, 7.0), 10.0, c_exp=4.0, cycle_time=1.0),
            report(1, (10.0,), 10.0, cycle_time=4.0),
        ]])

        assert flight.events == [
        E("mission", consistency="strict",
          t=0.0, x=0.0, clock="virtual", seed=None, strategy="parallel",
            true_width=None),
        E("episode", t=0.0, episode=1, x=0.0, mu=0.6493305794, sigma=0.2),
        E("cycle", t=1.0, episode=1, cycle=0, x=0.0, c_exp=4.0, c_fp_star=60.0, case="1",
            commit=False, cycle_time=1.0, d_all=2.0, d_to_min=5.0, exhausted=False,
            fp_star_first=10.0, fp_star_hallway=False, fss=[5.0, 7.0], min_c_new=50.0, origin=0.0,
            p_star=5.0,
            penalty=0.0, target=5.0, target_min=5.0),
        E("retarget", t=1.0, x=0.0, eta=11.0, reason="consistency", speed=0.5, target=5.0),
        E("cycle", t=5.0, episode=1, cycle=1, x=2.0, c_exp=0.0, c_fp_star=60.0,
            case="commit-at-once", commit=True, cycle_time=4.0, d_all=0.0, d_to_min=8.0,
            exhausted=False, fp_star_first=10.0, fp_star_hallway=False, fss=[10.0],
            min_c_new=50.0, origin=0.0,
            p_star=10.0, penalty=0.0, target=None, target_min=10.0),
        E("commit", t=5.0, episode=1, cycle=1, x=2.0, c_fp_star=60.0, case="commit-at-once",
            fp_star_first=10.0, observe_at=10.0, hallway=False),
        E("retarget", t=5.0, x=2.0, eta=21.0, reason="observe", speed=0.5, target=10.0),
        E("arrival", t=21.0, x=10.0, target=10.0),
        E("observation", t=23.0, x=10.0, classification="passable", mu=0.8, s=0.0, sigma=0.0,
            z=0.8),
        E("route", t=23.0, reason="passable", route="gate"),
        E("retarget", t=23.0, x=10.0, eta=34.0, reason="gate", speed=0.5, target=15.5),
        E("arrival", t=34.0, x=15.5, target=15.5),
        E("end", consistency="strict",
          t=34.0, cause=None, clock="virtual", cycles=2, distance=15.5, episodes=1,
            idle_time=1.0, mission_time=34.0, motion_time=31.0, observation_time=2.0,
            outcome="normal", planning_time=5.0, position=15.5, route="gate",
            route_reason="passable", seed=None,
            strategy="parallel", true_width=None, waiting_time=0.0),
        ]

    def test_case_2a_goes_to_target_min_and_waits_there(self) -> None:
        flight = fly([[
            report(0, (2.0, 6.0), 10.0, c_exp=10.0, cycle_time=1.0),
            report(1, (6.0,), 6.0, cycle_time=10.0),
        ]], true_width=1.5)

        assert flight.events == [
        E("mission", consistency="strict",
          t=0.0, x=0.0, clock="virtual", seed=None, strategy="parallel",
            true_width=None),
        E("episode", t=0.0, episode=1, x=0.0, mu=0.6493305794, sigma=0.2),
        E("cycle", t=1.0, episode=1, cycle=0, x=0.0, c_exp=10.0, c_fp_star=60.0, case="2-a",
            commit=False, cycle_time=1.0, d_all=5.0, d_to_min=2.0, exhausted=False,
            fp_star_first=10.0, fp_star_hallway=False, fss=[2.0, 6.0], min_c_new=50.0, origin=0.0,
            p_star=2.0,
            penalty=6.0, target=2.0, target_min=2.0),
        E("retarget", t=1.0, x=0.0, eta=5.0, reason="consistency", speed=0.5, target=2.0),
        E("cycle", t=11.0, episode=1, cycle=1, x=2.0, c_exp=0.0, c_fp_star=60.0,
            case="commit-at-once", commit=True, cycle_time=10.0, d_all=0.0, d_to_min=4.0,
            exhausted=False, fp_star_first=6.0, fp_star_hallway=False, fss=[6.0], min_c_new=50.0,
            origin=0.0, p_star=6.0,
            penalty=0.0, target=None, target_min=6.0),
        E("commit", t=11.0, episode=1, cycle=1, x=2.0, c_fp_star=60.0, case="commit-at-once",
            fp_star_first=6.0, observe_at=6.0, hallway=False),
        E("retarget", t=11.0, x=2.0, eta=19.0, reason="observe", speed=0.5, target=6.0),
        E("arrival", t=19.0, x=6.0, target=6.0),
        E("observation", t=21.0, x=6.0, classification="passable", mu=1.180297809, s=0.16,
            sigma=0.1249390095, z=1.520116835),
        E("route", t=21.0, reason="passable", route="gate"),
        E("retarget", t=21.0, x=6.0, eta=40.0, reason="gate", speed=0.5, target=15.5),
        E("arrival", t=40.0, x=15.5, target=15.5),
        E("end", consistency="strict",
          t=40.0, cause=None, clock="virtual", cycles=2, distance=15.5, episodes=1,
            idle_time=7.0, mission_time=40.0, motion_time=31.0, observation_time=2.0,
            outcome="normal", planning_time=11.0, position=15.5, route="gate",
            route_reason="passable", seed=None,
            strategy="parallel", true_width=None, waiting_time=0.0),
        ]
        assert flight.result.idle_time == 1.0 + 6.0  # cycle 0, then waiting at 2.0 from t=5

    def test_case_2b_commits_when_the_penalty_outweighs_the_gain(self) -> None:
        flight = fly([[report(0, (2.0, 6.0), 10.0, c_exp=10.0, cycle_time=1.0, c_new=57.0)]])

        assert flight.events == [
        E("mission", consistency="strict",
          t=0.0, x=0.0, clock="virtual", seed=None, strategy="parallel",
            true_width=None),
        E("episode", t=0.0, episode=1, x=0.0, mu=0.6493305794, sigma=0.2),
        E("cycle", t=1.0, episode=1, cycle=0, x=0.0, c_exp=10.0, c_fp_star=60.0, case="2-b",
            commit=True, cycle_time=1.0, d_all=5.0, d_to_min=2.0, exhausted=False,
            fp_star_first=10.0, fp_star_hallway=False, fss=[2.0, 6.0], min_c_new=57.0, origin=0.0,
            p_star=2.0,
            penalty=6.0, target=None, target_min=2.0),
        E("commit", t=1.0, episode=1, cycle=0, x=0.0, c_fp_star=60.0, case="2-b",
            fp_star_first=10.0, observe_at=10.0, hallway=False),
        E("retarget", t=1.0, x=0.0, eta=21.0, reason="observe", speed=0.5, target=10.0),
        E("arrival", t=21.0, x=10.0, target=10.0),
        E("observation", t=23.0, x=10.0, classification="passable", mu=0.8, s=0.0, sigma=0.0,
            z=0.8),
        E("route", t=23.0, reason="passable", route="gate"),
        E("retarget", t=23.0, x=10.0, eta=34.0, reason="gate", speed=0.5, target=15.5),
        E("arrival", t=34.0, x=15.5, target=15.5),
        E("end", consistency="strict",
          t=34.0, cause=None, clock="virtual", cycles=1, distance=15.5, episodes=1,
            idle_time=1.0, mission_time=34.0, motion_time=31.0, observation_time=2.0,
            outcome="normal", planning_time=1.0, position=15.5, route="gate",
            route_reason="passable", seed=None,
            strategy="parallel", true_width=None, waiting_time=0.0),
        ]

    def test_an_exhausted_planner_commits(self) -> None:
        flight = fly([[report(0, (4.0, 8.0), 8.0, cycle_time=1.0, exhausted=True)]],
                     true_width=1.5)

        assert flight.events == [
        E("mission", consistency="strict",
          t=0.0, x=0.0, clock="virtual", seed=None, strategy="parallel",
            true_width=None),
        E("episode", t=0.0, episode=1, x=0.0, mu=0.6493305794, sigma=0.2),
        E("cycle", t=1.0, episode=1, cycle=0, x=0.0, c_exp=0.0, c_fp_star=60.0, case="exhausted",
            commit=True, cycle_time=1.0, d_all=0.0, d_to_min=4.0, exhausted=True,
            fp_star_first=8.0, fp_star_hallway=False, fss=[4.0, 8.0], min_c_new=50.0, origin=0.0,
            p_star=4.0, penalty=0.0,
            target=None, target_min=4.0),
        E("commit", t=1.0, episode=1, cycle=0, x=0.0, c_fp_star=60.0, case="exhausted",
            fp_star_first=8.0, observe_at=8.0, hallway=False),
        E("retarget", t=1.0, x=0.0, eta=17.0, reason="observe", speed=0.5, target=8.0),
        E("arrival", t=17.0, x=8.0, target=8.0),
        E("observation", t=19.0, x=8.0, classification="passable", mu=1.472117723, s=0.04,
            sigma=0.03922322703, z=1.505029209),
        E("route", t=19.0, reason="passable", route="gate"),
        E("retarget", t=19.0, x=8.0, eta=34.0, reason="gate", speed=0.5, target=15.5),
        E("arrival", t=34.0, x=15.5, target=15.5),
        E("end", consistency="strict",
          t=34.0, cause=None, clock="virtual", cycles=1, distance=15.5, episodes=1,
            idle_time=1.0, mission_time=34.0, motion_time=31.0, observation_time=2.0,
            outcome="normal", planning_time=1.0, position=15.5, route="gate",
            route_reason="passable", seed=None,
            strategy="parallel", true_width=None, waiting_time=0.0),
        ]
# fmt: on

    def test_a_planner_that_stops_without_saying_exhausted_commits_as_exhausted(self) -> None:
        flight = fly([[report(0, (5.0, 7.0), 10.0, c_exp=4.0, cycle_time=1.0)]])

        assert skeleton(flight.events) == [
            ("mission", None),
            ("episode", None),
            ("cycle", "1"),
            ("retarget", "consistency"),
            ("commit", "exhausted"),
            ("retarget", "observe"),
            ("arrival", None),
            ("observation", None),
            ("route", "gate"),
            ("retarget", "gate"),
            ("arrival", None),
            ("end", "gate"),
        ]
        # The iteration ended at once (t=1): the robot had not moved yet.
        assert flight.events[4]["t"] == 1.0

    def test_every_report_is_read_in_order_even_those_made_in_no_time(self) -> None:
        scripts = [[
            report(0, (5.0, 7.0), 10.0, c_exp=4.0, cycle_time=0.0),
            report(1, (5.0, 7.0), 10.0, c_exp=4.0, cycle_time=0.0),
            report(2, (7.0,), 10.0, c_exp=4.0, cycle_time=2.0),
            report(3, (10.0,), 10.0, cycle_time=2.0),
        ]]  # fmt: skip
        flight = fly(scripts)

        cycles = [e for e in flight.events if e["event"] == "cycle"]
        assert [(e["cycle"], e["t"], e["x"]) for e in cycles] == [
            (0, 0.0, 0.0),
            (1, 0.0, 0.0),
            (2, 2.0, 1.0),
            (3, 4.0, 2.0),
        ]
        assert flight.planner.episodes[0].moved == [0.0, 0.0, 1.0, 2.0]
        assert flight.result.cycles == 4

    def test_committing_stops_the_planner_and_closes_its_episode(self) -> None:
        scripts = [[
            report(0, (2.0, 6.0), 10.0, c_exp=10.0, cycle_time=1.0, c_new=57.0),
            report(1, (6.0,), 6.0, cycle_time=10.0),
        ]]  # fmt: skip
        flight = fly(scripts)

        assert flight.planner.episodes[0].closed
        assert flight.result.cycles == 1  # cycle 1 was under way and was abandoned
        assert flight.result.planning_time == 1.0

    def test_the_robot_stops_at_target_min_when_a_cycle_runs_long(self) -> None:
        scripts = [[
            report(0, (2.0, 6.0), 10.0, c_exp=1.0, cycle_time=1.0),
            report(1, (2.0, 6.0), 10.0, c_exp=0.0, cycle_time=30.0),  # far longer than said
            report(2, (6.0,), 6.0, cycle_time=1.0),
        ]]  # fmt: skip
        flight = fly(scripts, true_width=1.5)

        cycles = [e for e in flight.events if e["event"] == "cycle"]
        assert [(e["t"], e["x"], e["target_min"]) for e in cycles] == [
            (1.0, 0.0, 2.0),
            (31.0, 2.0, 2.0),
            (32.0, 2.0, 6.0),
        ]


class TestAssess:
    """The quantities of §5 for one report."""

    def test_target_min_is_the_nearest_of_the_fss_and_fp_stars_first_point(self) -> None:
        view = assess(report(0, (6.0, 8.0), 4.0, c_exp=6.0), 1.0, WORLD)

        assert (view.target_min, view.d_to_min, view.d_all, view.penalty) == (4.0, 3.0, 3.0, 0.0)
        assert not view.settled

    def test_the_penalty_is_the_time_the_robot_would_stand(self) -> None:
        view = assess(report(0, (2.0, 8.0), 9.0, c_exp=10.0), 1.0, WORLD)

        assert (view.d_to_min, view.d_all, view.penalty) == (1.0, 5.0, 8.0)

    @pytest.mark.parametrize(
        ("fss", "fp", "settled"),
        [
            ((), 10.0, True),
            ((10.0,), 10.0, True),
            ((8.0,), 10.0, False),
            ((8.0, 10.0), 10.0, False),
        ],
    )
    def test_settled_means_empty_or_only_fp_stars_first_point(
        self, fss: tuple[float, ...], fp: float, settled: bool
    ) -> None:
        assert assess(report(0, fss, fp), 0.0, WORLD).settled is settled

    def test_points_behind_the_robot_are_not_targets(self) -> None:
        view = assess(report(0, (2.0, 8.0), 1.0), 3.0, WORLD)

        assert (view.target_min, view.observation_point) == (8.0, 3.0)


class TestOutcomes:
    """What the robot does after observing."""

    def test_impassable_takes_the_detour_from_the_observation_point(self) -> None:
        flight = fly([[report(0, (), 10.0, cycle_time=1.0)]], true_width=0.5)

        assert skeleton(flight.events)[-5:] == [
            ("observation", None),
            ("route", "detour"),
            ("retarget", "detour"),
            ("arrival", None),
            ("end", "detour"),
        ]
        assert flight.result.route == "detour"
        assert flight.result.position == WORLD.x0 - WORLD.l_detour
        # 20 s to x*, 2 s observing, then back 10 m and 30 m of hallway at 0.5 m/s.
        assert flight.result.mission_time == 1.0 + 20.0 + 2.0 + 80.0

    def test_a_robot_that_wrongly_believed_passable_detours_from_the_gate(self) -> None:
        robot = FixedEyeRobot(WORLD, true_width=0.6, seen=1.4)
        flight = fly([[report(0, (), 6.0, cycle_time=1.0)]], robot=robot)

        assert skeleton(flight.events)[-9:-1] == [
            ("observation", None),
            ("route", "gate"),
            ("retarget", "gate"),
            ("arrival", None),
            ("blocked", None),
            ("route", "detour"),
            ("retarget", "detour"),
            ("arrival", None),
        ]
        assert [e["x"] for e in flight.events if e["event"] == "arrival"] == [6.0, 10.5, -30.0]
        assert flight.result.route == "detour"
        # 12 s to 6, 2 s observing, 9 s to the gate, 81 s back through the hallway.
        assert flight.result.mission_time == 1.0 + 12.0 + 2.0 + 9.0 + 81.0

    def test_unknown_starts_a_new_episode_from_there_with_the_posterior(self) -> None:
        scripts = [
            [report(0, (), 4.0, cycle_time=1.0)],
            [report(0, (), 10.0, cycle_time=2.0, episode=2, origin=4.0)],
        ]
        flight = fly(scripts, true_width=0.7)

        first = flight.result.observations[0]
        assert first.classification == "unknown"
        assert [(x, n) for x, _b, n in flight.planner.started] == [(0.0, 1), (4.0, 2)]
        assert flight.planner.started[1][1] == Belief(first.mu, first.sigma)
        assert flight.result.episodes == 2
        assert [o.position for o in flight.result.observations] == [4.0, 10.0]
        # planning 1 + 2 s, 8 + 12 s to the points, 2 + 2 s observing, 0 or 80+ s afterwards.
        assert flight.result.idle_time == 3.0

    def test_classification_follows_fig_4(self) -> None:
        assert classify(WORLD, Belief(0.81, 0.05)) == "passable"
        assert classify(WORLD, Belief(0.59, 0.05)) == "impassable"
        assert classify(WORLD, Belief(0.79, 0.05)) == "unknown"
        assert classify(WORLD, Belief(0.70, 0.0)) == "impassable"  # exactly as wide: no way
        assert classify(WORLD, Belief(0.75, 0.05)) == "unknown"


class TestStrategies:
    """The built-in strategies share everything but their two criteria."""

    def test_the_one_list_of_names_is_the_list_of_strategies(self) -> None:
        """Scenario files and the CLI accept STRATEGY_NAMES; each names a strategy, in order."""
        assert tuple(STRATEGIES) == STRATEGY_NAMES
        assert all(STRATEGIES[name].name == name for name in STRATEGY_NAMES)

    def test_the_built_in_strategies_are_selectable_by_name(self) -> None:
        assert list(STRATEGIES) == [
            *("parallel", "sequential", "oracle", "naive"),
            *("hiding", "sliced", "prepared", "sliced-nearest", "goodwin"),
        ]
        assert get_strategy("naive") is STRATEGIES["naive"]
        assert STRATEGIES["oracle"].planner_timing == "none"

    def test_an_unknown_name_is_a_value_error_naming_the_choices(self) -> None:
        with pytest.raises(ValueError, match="expected one of parallel, sequential"):
            get_strategy("hasty")

    def test_sequential_stands_still_while_it_plans(self) -> None:
        scripts = [[
            report(0, (5.0, 7.0), 10.0, c_exp=4.0, cycle_time=1.0, c_new=50.0),
            report(1, (7.0,), 10.0, c_exp=4.0, cycle_time=4.0, c_new=57.0),
        ]]  # fmt: skip
        flight = fly(scripts, strategy="sequential")

        assert skeleton(flight.events)[:6] == [
            ("mission", None),
            ("episode", None),
            ("cycle", "refine"),  # 50 + 4 < 60
            ("cycle", "commit"),  # 57 + 4 >= 60
            ("commit", "commit"),
            ("retarget", "observe"),
        ]
        assert flight.result.idle_time == flight.result.planning_time == 5.0
        assert flight.result.mission_time == 5.0 + 20.0 + 2.0 + 11.0

    def test_naive_heads_for_p_star_past_nearer_candidates(self) -> None:
        scripts = [[
            report(0, (3.0, 6.0), 8.0, p_star=6.0, c_exp=4.0, cycle_time=1.0),
            report(1, (6.0,), 6.0, cycle_time=10.0),
        ]]  # fmt: skip
        flight = fly(scripts, strategy="naive", true_width=1.5)

        retargets = [e for e in flight.events if e["event"] == "retarget"]
        # Committing at t=11 keeps the robot heading for 6.0: no new command is needed.
        assert [(e["t"], e["target"], e["reason"]) for e in retargets] == [
            (1.0, 6.0, "consistency"),
            (15.0, 15.5, "gate"),
        ]
        cycles = [e for e in flight.events if e["event"] == "cycle"]
        assert (cycles[1]["x"], cycles[0]["target_min"]) == (5.0, 3.0)  # passed 3.0

    def test_naive_observes_where_it_stands_once_past_fp_stars_first_point(self) -> None:
        scripts = [[
            report(0, (3.0, 6.0), 4.0, p_star=6.0, c_exp=4.0, cycle_time=1.0),
            report(1, (6.0,), 4.0, c_exp=0.0, cycle_time=10.0, exhausted=True),
        ], [report(0, (), 10.0, episode=2, origin=5.0)]]  # fmt: skip
        flight = fly(scripts, strategy="naive", true_width=1.5)

        commit = next(e for e in flight.events if e["event"] == "commit")
        assert (commit["x"], commit["fp_star_first"], commit["observe_at"]) == (5.0, 4.0, 5.0)
        assert flight.result.observations[0].position == 5.0

    def test_a_users_own_criteria_plug_in_without_changing_pacexec(self) -> None:
        def never_wait(view: CycleView) -> Verdict:
            verdict = paper_commitment(view)
            return Verdict(True, "eager") if verdict.case == "2-a" else verdict

        mine = Strategy("eager", consistency=stand_still, commitment=never_wait)
        flight = fly(
            [[report(0, (2.0, 6.0), 10.0, c_exp=10.0, cycle_time=1.0)]], strategy=mine
        )

        assert ("commit", "eager") in skeleton(flight.events)
        assert flight.result.strategy == "eager"


class BrokenRobot(SimulatedRobot):
    """A simulated robot with one broken call."""

    def __init__(self, broken: str, how: str) -> None:
        super().__init__(WORLD, true_width=0.8, rng=np.random.default_rng(0))
        self.broken = broken
        self.how = how

    async def _fault(self) -> None:
        if self.how == "raise":
            raise ConnectionResetError("link down")
        await asyncio.Event().wait()  # never answers

    async def move_to(self, target: float, speed: float) -> float:
        if self.broken == "move_to":
            await self._fault()
        return await super().move_to(target, speed)

    async def arrived(self) -> float:
        if self.broken == "arrived":
            await self._fault()
        return await super().arrived()

    async def observe(self, duration: float) -> float:
        if self.broken == "observe":
            await self._fault()
        return await super().observe(duration)


class FailingEpisode(ScriptedEpisode):
    pass


class TestFaults:
    """A fault ends the mission with outcome "fault" and a cause; the trace says so."""

    @pytest.mark.parametrize(
        ("broken", "how", "cause"),
        [
            ("move_to", "raise", "MotionError: robot.move_to() raised ConnectionResetError"),
            ("move_to", "hang", "MotionError: robot.move_to() did not answer within 5 s"),
            ("arrived", "hang", "MotionError: robot.arrived() did not answer within 25 s"),
            ("observe", "raise", "ObservationError: robot.observe() raised ConnectionResetError"),
            ("observe", "hang", "ObservationError: robot.observe() did not answer within 7 s"),
        ],
    )
    def test_a_robot_call_that_fails_or_misses_its_deadline_is_a_fault(
        self, broken: str, how: str, cause: str
    ) -> None:
        flight = fly([[report(0, (), 10.0, cycle_time=1.0)]], robot=BrokenRobot(broken, how))

        assert flight.result.outcome == "fault"
        assert flight.result.cause is not None
        assert flight.result.cause.startswith(cause)
        assert flight.events[-1]["event"] == "end"
        assert flight.events[-1]["outcome"] == "fault"

    def test_a_planner_that_raises_is_a_fault(self) -> None:
        planner = ScriptedPlanner([[report(0, (5.0,), 10.0, c_exp=1.0)]], fail=ValueError("bug"))
        flight = fly([], planner=planner)

        assert flight.result.outcome == "fault"
        assert flight.result.cause == "PlannerError: the planner raised ValueError: bug"
        assert planner.episodes[0].closed

    def test_a_cancelled_mission_traces_its_end_and_keeps_a_partial_result(self) -> None:
        trace = Trace.in_memory()
        robot = SimulatedRobot(WORLD, true_width=0.8, rng=np.random.default_rng(0))
        planner = ScriptedPlanner([[report(0, (), 10.0, cycle_time=1.0)]])
        executive = Executive(WORLD, robot, planner, "parallel", trace=trace)

        async def main() -> None:
            task = asyncio.create_task(executive.run())
            await asyncio.sleep(5.0)
            task.cancel()
            with pytest.raises(asyncio.CancelledError):
                await task

        run(main())

        partial = executive.partial()
        assert (partial.outcome, partial.mission_time, partial.cycles) == ("cancelled", 5.0, 1)
        assert isinstance(trace.sink, MemorySink)
        assert trace.sink.events[-1]["outcome"] == "cancelled"
        assert trace.sink.events[-1]["t"] == 5.0

    def test_a_second_cancel_during_the_stop_still_stops_the_robot(self) -> None:
        trace = Trace.in_memory()
        sim = SimulatedRobot(WORLD, true_width=0.8, rng=np.random.default_rng(0))
        robot = SlowStop(sim, delay=0.5)
        # The robot drives towards 10 m from t = 1 s; the mission is cancelled at 5 s.
        planner = ScriptedPlanner([[report(0, (10.0,), 10.0, cycle_time=1.0, c_exp=100.0)]])
        executive = Executive(WORLD, robot, planner, "parallel", trace=trace)

        async def main() -> float:
            task = asyncio.create_task(executive.run())
            await asyncio.sleep(5.0)
            task.cancel()
            await asyncio.sleep(0.2)  # the stop is under way
            task.cancel()
            with pytest.raises(asyncio.CancelledError):
                await task
            stopped_at = await sim.position()
            await asyncio.sleep(5.0)
            assert await sim.position() == stopped_at  # it no longer moves
            return stopped_at

        stopped_at = run(main())

        assert isinstance(trace.sink, MemorySink)
        [stop] = [e for e in trace.sink.events if e["event"] == "stop"]
        assert (stop["reason"], stop["x"]) == ("cancelled", pytest.approx(stopped_at))
        assert trace.sink.events[-1]["outcome"] == "cancelled"

    def test_a_criterion_that_raises_is_an_error_raised_with_the_trace_and_result_agreeing(
        self,
    ) -> None:
        def broken(view: CycleView) -> Verdict:
            raise ZeroDivisionError("the criterion divided by zero")

        trace = Trace.in_memory()
        robot = SimulatedRobot(WORLD, true_width=0.8, rng=np.random.default_rng(0))
        planner = ScriptedPlanner([[report(0, (10.0,), 10.0, cycle_time=1.0)]])
        strategy = Strategy("broken", towards_target_min, broken)
        executive = Executive(WORLD, robot, planner, strategy, trace=trace)

        with pytest.raises(ZeroDivisionError, match="divided by zero"):
            run(executive.run())

        partial = executive.partial()
        assert isinstance(trace.sink, MemorySink)
        end = trace.sink.events[-1]
        assert (partial.outcome, end["outcome"]) == ("error", "error")
        assert partial.cause == end["cause"] == "ZeroDivisionError: the criterion divided by zero"
        assert [e["reason"] for e in trace.sink.events if e["event"] == "stop"] == ["error"]


class SlowStop:
    """A robot whose stop takes ``delay`` seconds to be carried out."""

    def __init__(self, robot: SimulatedRobot, delay: float) -> None:
        self.robot, self.delay = robot, delay

    async def position(self) -> float:
        return await self.robot.position()

    async def move_to(self, target: float, speed: float) -> float:
        return await self.robot.move_to(target, speed)

    async def stop(self) -> float:
        await asyncio.sleep(self.delay)
        return await self.robot.stop()

    async def arrived(self) -> float:
        return await self.robot.arrived()

    async def observe(self, duration: float) -> float:
        return await self.robot.observe(duration)


# -- invariants over random planners -----------------------------------------------------------


class RandomEpisode:
    """A planner double that behaves like a real one in what the executive relies on.

    The FSS only shrinks; FP*'s first point is always the previous one or an FSS point; so every
    point stays at or ahead of the previous target_min.
    """

    def __init__(self, rng: np.random.Generator, world: World, position: float, number: int):
        self._rng = rng
        self._number = number
        self._origin = position
        ahead = [float(g) for g in PlannerSettings().grid(world) if g >= position - 1e-9]
        size = int(rng.integers(0, min(len(ahead), 5) + 1))
        self._fss = sorted(float(g) for g in rng.choice(ahead, size=size, replace=False))
        self._fp = float(rng.choice(ahead))
        self._cycle = -1
        self._last = int(rng.integers(0, 8))

    def __aiter__(self) -> AsyncIterator[CycleReport]:
        return self

    async def __anext__(self) -> CycleReport:
        if self._cycle >= self._last:
            raise StopAsyncIteration
        self._cycle += 1
        rng = self._rng
        if self._cycle > 0 and self._fss:
            keep = rng.random(len(self._fss)) < 0.7
            candidates = [*self._fss, self._fp]
            self._fp = float(candidates[int(rng.integers(len(candidates)))])
            self._fss = [p for p, k in zip(self._fss, keep, strict=True) if k]
        cycle_time = float(rng.choice([0.0, rng.uniform(0.0, 15.0)]))
        await asyncio.sleep(cycle_time)
        c_fp = 60.0
        return CycleReport(
            episode=self._number,
            cycle=self._cycle,
            origin=self._origin,
            fss=tuple(self._fss),
            p_star=self._fss[0] if self._fss else None,
            min_c_new=float(rng.uniform(40.0, 60.0)) if self._fss else INF,
            c_fp_star=c_fp,
            fp_star_first=self._fp,
            c_exp_next=float(rng.uniform(0.0, 20.0)),
            cycle_time=cycle_time,
            exhausted=self._cycle == self._last,
        )

    def robot_moved(self, position: float) -> None:
        pass

    async def aclose(self) -> None:
        pass


class RandomPlanner:
    def __init__(self, seed: int, world: World) -> None:
        self._rng = np.random.default_rng(seed)
        self._world = world

    def episode(self, position: float, belief: Belief, *, number: int = 1) -> PlanningEpisode:
        return RandomEpisode(self._rng, self._world, position, number)


class TestInvariants:
    """Properties of every mission, over random planners, widths and seeds."""

    @settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(
        seed=st.integers(0, 2**32 - 1),
        strategy=st.sampled_from(["parallel", "sequential", "oracle"]),
        width=st.floats(0.3, 1.1),
    )
    def test_consistent_strategies_keep_every_invariant(
        self, seed: int, strategy: str, width: float
    ) -> None:
        flight = fly(
            [], strategy=strategy, true_width=width, seed=seed, planner=RandomPlanner(seed, WORLD)
        )

        check_invariants(flight, WORLD, strategy)

    @settings(max_examples=30, deadline=None)
    @given(seed=st.integers(0, 2**32 - 1), width=st.floats(0.3, 1.1))
    def test_naive_still_ends_at_the_destination_with_its_times_adding_up(
        self, seed: int, width: float
    ) -> None:
        flight = fly(
            [], strategy="naive", true_width=width, seed=seed, planner=RandomPlanner(seed, WORLD)
        )
        result = flight.result

        total = result.motion_time + result.observation_time + result.idle_time
        assert result.mission_time == pytest.approx(total, abs=1e-9)
        assert result.position in (WORLD.x_gate + WORLD.l_after, WORLD.x0 - WORLD.l_detour)
