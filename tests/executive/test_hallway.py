"""The hallway without looking, as the executive sees it (docs/model.md section 10)."""

from __future__ import annotations

from pathlib import Path

import pytest

from pacexec import World, load_scenario, run_mission_sync
from pacexec._executive.criteria import assess
from pacexec._planning.episode import bound_evaluations
from pacexec._planning.hiding.coarse import coarse_evaluations
from pacexec.testing import cycle_report
from tests.support import WORLD

from .test_executive import fly

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = load_scenario(ROOT / "scenarios" / "default.yaml")


class TestTheStrictCriterion:
    def test_while_the_hallway_is_fp_star_the_robot_stands(self) -> None:
        report = cycle_report(0, (3.0, 6.0), 2.0, fp_star_hallway=True, c_exp_next=4.0)
        view = assess(report, 2.0, WORLD)
        assert view.target_min == 2.0
        assert view.d_to_min == 0.0
        assert view.takes_hallway
        # the same FSS with FP* a look at 2 m lets it drive on to 3 m
        looks = assess(cycle_report(0, (3.0, 6.0), 6.0, c_exp_next=4.0), 2.0, WORLD)
        assert looks.target_min == 3.0
        assert not looks.takes_hallway

    def test_an_fss_point_where_the_robot_stands_does_not_settle_the_hallway(self) -> None:
        # fp_star_first is the robot's position when FP* is the hallway: one FSS point there
        # is a look still to decide against it, not FP*'s own point
        report = cycle_report(0, (2.0,), 2.0, fp_star_hallway=True)
        assert not assess(report, 2.0, WORLD).settled
        assert assess(cycle_report(0, (), 2.0, fp_star_hallway=True), 2.0, WORLD).settled


class TestScriptedMissions:
    def test_a_commitment_to_the_hallway_drives_it_without_looking(self) -> None:
        flight = fly([[cycle_report(0, (), 0.0, fp_star_hallway=True, cycle_time=0.5)]])
        result, events = flight.result, flight.events
        assert result.outcome == "normal"
        assert result.route == "detour"
        assert result.route_reason == "hallway-now"
        assert result.observations == ()
        assert result.position == WORLD.destination("detour")
        assert result.mission_time == pytest.approx(0.5 + WORLD.l_detour / WORLD.v_max)
        commit = next(e for e in events if e["event"] == "commit")
        assert commit["hallway"] is True
        route = next(e for e in events if e["event"] == "route")
        assert route == {**route, "route": "detour", "reason": "hallway-now"}
        assert result.summary()["route_reason"] == "hallway-now"

    def test_it_stands_while_the_hallway_is_fp_star_then_looks_when_a_look_wins(self) -> None:
        # cycle 0: the hallway is FP*, looks at 4 and 6 m may still beat it; cycle 1: x* wins
        flight = fly(
            [[
                cycle_report(0, (4.0, 6.0), 0.0, fp_star_hallway=True, c_exp_next=4.0,
                             min_c_new=50.0, c_fp_star=60.0),
                cycle_report(1, (10.0,), 10.0, cycle_time=4.0),
            ]],
            strategy="parallel",
        )  # fmt: skip
        result, events = flight.result, flight.events
        first = next(e for e in events if e["event"] == "cycle")
        assert first["fp_star_hallway"] is True
        assert first["target"] == 0.0
        assert result.observations[0].position == 10.0  # x*: exact, the mission ends
        assert result.route_reason in ("passable", "impassable", "blocked")
        assert result.idle_time == pytest.approx(5.0)  # stood through both cycles


class TestShippedScenarios:
    @pytest.mark.parametrize("strategy", ["hiding", "parallel", "sequential"])
    def test_where_the_hallway_is_optimal_every_strategy_takes_it_without_looking(
        self, strategy: str
    ) -> None:
        result = run_mission_sync(DEFAULT.with_p_passable(0.05), strategy=strategy, seed=3)
        assert result.route_reason == "hallway-now"
        assert result.observations == ()

    def test_hiding_stands_two_slices_before_it_takes_the_hallway(self) -> None:
        # the robot's own point with the coarse pass, then the coarse pass's incumbent: once
        # that look does not beat the hallway, the hallway is trusted (issue 23)
        scenario = DEFAULT.with_p_passable(0.1)
        settings = scenario.planner
        world = scenario.world
        n_noisy = world.candidate_space(settings.n_grid).first_looks(world.x0).size - 1
        evaluations = 2 * settings.n_bins + coarse_evaluations(settings, n_noisy)
        result = run_mission_sync(scenario, strategy="hiding", seed=0)
        assert result.route_reason == "hallway-now"
        assert result.idle_time == pytest.approx(settings.tau * evaluations)
        hallway = world.l_detour / world.v_max
        assert result.mission_time == pytest.approx(hallway + settings.tau * evaluations)

    @pytest.mark.parametrize("strategy", ["hiding", "parallel", "sequential"])
    def test_where_the_bound_proves_it_every_strategy_stands_only_for_the_bound(
        self, strategy: str
    ) -> None:
        scenario = DEFAULT.with_p_passable(0.05)  # the bound proves the hallway up to 0.051
        settings, world = scenario.planner, scenario.world
        n = world.candidate_space(settings.n_grid).first_looks(world.x0).size
        result = run_mission_sync(scenario, strategy=strategy, seed=3)
        assert result.route_reason == "hallway-now"
        assert result.idle_time == pytest.approx(settings.tau * bound_evaluations(settings, n))

    def test_the_forced_look_never_takes_it(self) -> None:
        scenario = DEFAULT.with_p_passable(0.05)
        world = World.model_validate({**scenario.world.model_dump(), "detour_now": False})
        forced = scenario.model_copy(update={"world": world})
        result = run_mission_sync(forced, strategy="hiding", seed=3)
        assert result.route_reason != "hallway-now"
        assert len(result.observations) >= 1
