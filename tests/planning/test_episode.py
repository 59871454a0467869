"""One episode state driven by schedules (pacexec/_planning/episode.py)."""

from __future__ import annotations

import asyncio

import numpy as np
import pytest

from pacexec._clock import run
from pacexec._model import World
from pacexec._planning.episode import EpisodeState, WholeCycles
from pacexec._planning.hiding.slicing import SlicedPlanner
from pacexec._planning.planner import AnytimeEpisode, AnytimePlanner
from pacexec._planning.report import CycleReport, Forecast

from .sliced_support import DEFAULT, SETTINGS


class RefinePStarAlone:
    """A schedule of a test's own: each refinement cycle expands p* only, then ends the cycle
    with the state's own end-of-cycle code."""

    def __init__(self) -> None:
        self.refined: list[float] = []

    async def step(self, state: EpisodeState[float]) -> CycleReport[float]:
        forest = state.the_forest()
        live = np.flatnonzero(state.fss & state.alive)
        star = int(live[np.argmin((forest.c_temp - state.dc)[live])])
        one = np.zeros(forest.n_candidates, dtype=bool)
        one[star] = True
        self.refined.append(state.point(star))

        def work() -> None:
            state.expand(one)
            state.set_dc(one, only=star)

        charged = await state.charge(work, state.settings.tau * forest.evaluations(one))
        return state.end_cycle(charged)


def reports_of(episode: AnytimeEpisode[float], n: int) -> tuple[list[CycleReport[float]], float]:
    """The first ``n`` reports of ``episode`` (the robot standing) and the clock after them."""

    async def main() -> tuple[list[CycleReport[float]], float]:
        out: list[CycleReport[float]] = []
        async for report in episode:
            out.append(report)
            if len(out) == n:
                break
        return out, asyncio.get_running_loop().time()

    return run(main())


class TestSchedules:
    def test_a_schedule_of_its_own_drives_the_one_state_through_its_surface(self) -> None:
        world = DEFAULT.world
        planner = AnytimePlanner(world, settings=SETTINGS)
        schedule = RefinePStarAlone()
        episode = AnytimeEpisode(planner, world.x0, world.prior, 1, refine=schedule)

        reports, t = reports_of(episode, 4)

        assert [r.cycle for r in reports] == [0, 1, 2, 3]
        # each refinement cycle refined the p* of the report before it, and that one only
        assert schedule.refined == [r.p_star for r in reports[:-1]]
        depths = {c.x: c.depth for c in episode.candidates()}
        assert sum(depths.values()) == 3
        assert all(depths[x] >= 1 for x in schedule.refined)
        # the state charged every step, and nothing else moved the clock
        assert t == pytest.approx(sum(r.cycle_time for r in reports), abs=1e-9)

    def test_the_plain_planner_runs_whole_cycles_and_a_sliced_one_its_own_schedules(
        self,
    ) -> None:
        world = DEFAULT.world
        plain = AnytimePlanner(world, settings=SETTINGS).episode(world.x0, world.prior)
        sliced = SlicedPlanner(world, settings=SETTINGS).episode(world.x0, world.prior)
        assert isinstance(plain.first, WholeCycles)
        assert plain.refine is plain.first
        assert type(sliced.first).__name__ == "SlicedFirstCycle"
        assert type(sliced.refine).__name__ == "SlicedRefinement"
        whole = SlicedPlanner(world, settings=SETTINGS, refine="whole")
        assert isinstance(whole.episode(world.x0, world.prior).refine, WholeCycles)

    @pytest.mark.parametrize("refine", ["sliced", "whole"])
    def test_every_step_charges_once_through_the_state(
        self, refine: str, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        charges: list[float] = []
        charge = EpisodeState.charge

        async def counted(self: EpisodeState[float], work: object, cost: float) -> float:
            charged = await charge(self, work, cost)  # type: ignore[arg-type]
            charges.append(charged)
            return charged

        monkeypatch.setattr(EpisodeState, "charge", counted)
        world = DEFAULT.world
        planner = SlicedPlanner(world, settings=SETTINGS, refine=refine)  # type: ignore[arg-type]
        reports, t = reports_of(planner.episode(world.x0, world.prior), 30)

        assert [r.cycle_time for r in reports] == charges
        assert t == pytest.approx(sum(charges), abs=1e-9)


class TestTheState:
    def test_the_incumbent_rule_at_a_report_is_the_states_fp_star(self) -> None:
        world = World()  # the hallway now is allowed: FP* may be it
        assert world.detour_now
        episode = AnytimePlanner(world, settings=SETTINGS).episode(world.x0, world.prior)
        reports, _ = reports_of(episode, 2)
        state = episode.state
        n = state.the_forest().n_candidates
        # applying the rule again from FP* changes nothing; from x* it finds FP* too
        assert state.best_plan(state.alive, state.fp_star) == state.fp_star
        assert state.best_plan(state.alive, n - 1) == state.fp_star
        assert reports[-1].c_fp_star == state.plan_costs()[state.fp_star]
        # the best look is never the hallway
        assert state.best_plan(state.alive, n - 1, hallway=False) < n

    def test_the_forecast_is_kept_until_the_robot_is_next_said_to_have_moved(self) -> None:
        world = DEFAULT.world
        episode = SlicedPlanner(world, settings=SETTINGS).episode(world.x0, world.prior)
        episode.robot_moved(1.0)
        episode.robot_heading(Forecast(4.0, 0.5))
        state = episode.state
        assert (state.position, state.forecast) == (1.0, Forecast(4.0, 0.5))
        assert state.travel(10) == (4.0, 0.5 * SETTINGS.tau * 10)
        episode.robot_heading(Forecast.standing())
        assert state.travel(10) == (None, 0.0)
        episode.robot_moved(1.5)
        assert state.forecast is None
        # not told: on at v_max towards the exact point
        assert state.travel(10) == (world.x_star, world.v_max * SETTINGS.tau * 10)

    @pytest.mark.parametrize(
        ("forecast", "message"),
        [
            (Forecast("ahead", 0.5), "heading must be a point"),
            (Forecast(4.0, -0.5), "speed must be finite and >= 0"),
            (Forecast(4.0, float("nan")), "speed must be finite and >= 0"),
        ],
    )
    def test_a_forecast_that_is_not_one_is_refused(
        self, forecast: Forecast[object], message: str
    ) -> None:
        world = DEFAULT.world
        episode = AnytimePlanner(world, settings=SETTINGS).episode(world.x0, world.prior)
        with pytest.raises(ValueError, match=message):
            episode.robot_heading(forecast)  # type: ignore[arg-type]
