"""Simulated missions wired from scenarios: the real planner, the wall clock, the factory."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import ClassVar

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from pacexec import ExpectedGain, Stand, load_scenario, towards_target_min
from pacexec._clock import run
from pacexec._edges.mission import Mission, anytime_planner, run_mission_sync
from pacexec._edges.scenario import Scenario
from pacexec._edges.trace import MemorySink, Trace
from pacexec._executive import STRATEGIES
from pacexec._model import World
from pacexec._planning import AnytimePlanner, Planner, PlannerSettings
from pacexec._robot import SimulatedRobot
from pacexec.testing import ScriptedPlanner
from tests.support import Flight, check_invariants, decisions, one_core_each, report


class TestConsistencyByName:
    """The scenario's ``consistency`` (or Mission's) is the named criterion in the strategy."""

    DEFAULT = Path(__file__).parents[2] / "scenarios" / "default.yaml"

    def test_it_runs_as_the_strategy_built_by_hand(self) -> None:
        scenario = load_scenario(self.DEFAULT)
        by_hand = dataclasses.replace(STRATEGIES["hiding"], consistency=towards_target_min)

        named = run_mission_sync(scenario.with_overrides(consistency="strict"))
        argument = run_mission_sync(scenario, consistency="strict")
        built = run_mission_sync(scenario, strategy=by_hand)
        own = run_mission_sync(scenario)  # hiding's own criterion, expected gain

        assert named.mission_time == argument.mission_time == built.mission_time == 25.15
        assert (named.consistency, built.consistency, own.consistency) == (
            "strict",
            "strict",
            "expected-gain",
        )
        assert own.mission_time == 24.35  # it matters in this world: 0.8 s sooner

    def test_the_strategy_shows_the_criterion(self) -> None:
        scenario = load_scenario(self.DEFAULT).with_overrides(consistency="stand")

        assert isinstance(Mission(scenario).strategy.consistency, Stand)
        assert Mission(scenario, consistency="strict").strategy.consistency is towards_target_min
        assert isinstance(Mission(load_scenario(self.DEFAULT)).strategy.consistency, ExpectedGain)


class TestPlannerFactory:
    def test_the_oracle_asks_for_a_planner_that_takes_no_time(self) -> None:
        timings: list[str] = []

        def factory(world: World, timing: str, scenario: Scenario) -> Planner:
            timings.append(timing)
            return ScriptedPlanner([[report(0, (), 10.0, cycle_time=0.0)]])

        result = run_mission_sync(Scenario(), strategy="oracle", planner=factory)
        run_mission_sync(Scenario(), strategy="parallel", planner=factory)

        assert timings == ["none", "modelled"]
        assert result.planning_time == 0.0

    def test_the_default_factory_gives_the_planner_the_scenarios_settings(self) -> None:
        wanted = PlannerSettings(n_grid=11, n_bins=4, tau=0.01, factor=2.0, min_reach=1e-3)
        scenario = Scenario(planner=wanted)

        planner = anytime_planner(scenario.world, "none", scenario)

        assert isinstance(planner, AnytimePlanner)
        assert planner.settings == wanted.model_copy(update={"timing": "none"})
        assert planner.timing == "none"
        mission = Mission(scenario, strategy="parallel")
        assert isinstance(mission.planner, AnytimePlanner)
        assert mission.planner.settings == wanted


class TestMission:
    """Missions built from scenarios."""

    def test_a_missions_width_and_noise_come_from_the_seed(self) -> None:
        a = Mission(
            Scenario(seed=3), strategy="parallel", planner=lambda w, t, s: ScriptedPlanner([])
        )
        b = Mission(
            Scenario(seed=3), strategy="parallel", planner=lambda w, t, s: ScriptedPlanner([])
        )
        c = Mission(
            Scenario(seed=4), strategy="parallel", planner=lambda w, t, s: ScriptedPlanner([])
        )

        assert a.true_width == b.true_width != c.true_width
        assert a.width_sampled


def fly_mission(scenario: Scenario, strategy: str, clock: str = "virtual") -> Flight:
    """Run a scenario's mission with the real planner."""
    sink = MemorySink()
    mission = Mission(scenario, strategy=strategy, trace=Trace(sink))
    result = run(mission.run(), clock=clock)  # type: ignore[arg-type]
    assert isinstance(mission.robot, SimulatedRobot)  # a corridor scenario's robot
    return Flight(result, sink.events, ScriptedPlanner([]), mission.robot)


class TestRealPlanner:
    """The executive with pacexec's anytime planner."""

    # One test a strategy, so that parallel workers share them out. Together they reach every
    # branch of pacexec that the 100 examples drawn over the three strategies reached before
    # (measured with coverage --branch), with fewer missions of the oracle: it plans in no
    # time whatever tau is, so each of its missions refines to exhaustion (about 1 s at the
    # two slower speeds, against some 0.05 s for most missions of the others), and it takes
    # fewer of the executive's branches (it commits at once or when exhausted). The explicit
    # examples are the rare branch no draw is sure to meet: an episode opening next to the
    # gate with an empty FSS (no p*, min C_new infinite) and committing at once.
    EXAMPLES: ClassVar[dict[str, int]] = {"parallel": 25, "sequential": 25, "oracle": 10}
    EMPTY_FSS: ClassVar[dict[str, tuple[float, float, float, int]]] = {
        "parallel": (0.8654301183082771, 0.005, 2.0, 1890757087),
        "sequential": (0.5052996349112613, 0.05, 2.0, 1250760152),
    }

    @pytest.mark.parametrize("strategy", ["parallel", "sequential", "oracle"])
    def test_every_invariant_holds_over_scenarios_and_seeds(self, strategy: str) -> None:
        def mission(p: float, tau: float, v_max: float, seed: int) -> None:
            world = World(p_passable=p, v_max=v_max)
            scenario = Scenario(world=world, planner=PlannerSettings(tau=tau), seed=seed)
            flight = fly_mission(scenario, strategy)

            check_invariants(flight, world, strategy)

        if strategy in self.EMPTY_FSS:
            mission = example(*self.EMPTY_FSS[strategy])(mission)
        check = settings(
            max_examples=self.EXAMPLES[strategy],
            deadline=None,
            suppress_health_check=[HealthCheck.too_slow],
        )(
            given(
                p=st.floats(0.05, 0.95),
                tau=st.sampled_from([0.0, 0.005, 0.05, 0.2]),
                v_max=st.sampled_from([0.25, 0.5, 2.0]),
                seed=st.integers(0, 2**31),
            )(mission)
        )
        check()

    def test_the_same_inputs_give_the_same_trace(self) -> None:
        a = fly_mission(Scenario(seed=11), "parallel")
        b = fly_mission(Scenario(seed=11), "parallel")

        assert a.events == b.events

    def test_the_oracle_plans_in_no_time_and_refines_to_the_end(self) -> None:
        flight = fly_mission(Scenario(seed=2), "oracle")

        assert flight.result.planning_time == 0.0
        cases = [e["case"] for e in flight.events if e["event"] == "commit"]
        assert set(cases) <= {"commit-at-once", "exhausted"}


@one_core_each
class TestWallClock:
    """On the wall clock the same scenario makes the same decisions in the same order."""

    def test_decisions_match_the_virtual_clock_while_the_robot_moves_during_planning(
        self,
    ) -> None:
        from pacexec._edges.scenario import load_scenario

        scenario = load_scenario(Path(__file__).resolve().parents[2] / "scenarios" / "tiny.yaml")
        virtual = fly_mission(scenario, "parallel", "virtual")
        wall = fly_mission(scenario, "parallel", "wall")

        assert decisions(wall.events) == decisions(virtual.events)
        assert len(decisions(virtual.events)) >= 6
        assert wall.result.clock == "wall"
        assert wall.result.mission_time == pytest.approx(virtual.result.mission_time, abs=0.25)
        # The planner computed off the loop: the robot drove during part of the planning.
        assert wall.result.idle_time < wall.result.planning_time - 0.05
