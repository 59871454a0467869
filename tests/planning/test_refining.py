"""Sliced refinement cycles (pacexec/_planning/refining.py): exactly the whole cycles, in slices."""

from __future__ import annotations

import asyncio
import itertools
import math

import pytest

from pacexec._clock import run
from pacexec._model import Belief, World
from pacexec._planning.hiding.slicing import Refine, SlicedPlanner
from pacexec._planning.planner import CandidateState
from pacexec._planning.report import CycleReport, Forecast

from .sliced_support import CASES, DEFAULT, EPS, SETTINGS, belief_at

Cycle = tuple[list[CycleReport], tuple[CandidateState, ...], float]
"""The reports of one cycle (its slices), the candidates after it, the clock after it."""


def cycles(world: World, origin: float, belief: Belief, refine: Refine, n: int = 4) -> list[Cycle]:
    """The first ``n`` cycles of an episode with the robot standing at ``origin``."""

    async def main() -> list[Cycle]:
        loop = asyncio.get_running_loop()
        ep = SlicedPlanner(world, settings=SETTINGS, refine=refine).episode(origin, belief)
        out: list[Cycle] = []
        reports: list[CycleReport] = []
        async for report in ep:
            reports.append(report)
            if report.pending == 0:
                out.append((reports, ep.candidates(), loop.time()))
                reports = []
                if len(out) == n:
                    break
        return out

    return run(main())


class TestSlicedRefinement:
    @pytest.mark.parametrize(("p", "sigma", "origin"), CASES)
    def test_finished_sliced_refinement_cycles_equal_the_whole_ones(
        self, p: float, sigma: float, origin: float
    ) -> None:
        world = DEFAULT.world
        belief = belief_at(world, p, sigma)
        whole = cycles(world, origin, belief, "whole")
        sliced = cycles(world, origin, belief, "sliced")
        assert len(sliced) == len(whole)
        for (w_reports, w_cands, w_t), (s_reports, s_cands, s_t) in zip(whole, sliced, strict=True):
            w_last, s_last = w_reports[-1], s_reports[-1]
            if w_last.cycle > 0:
                assert len(w_reports) == 1  # whole: one report a cycle
            # the same FSS, FP*, costs and predictions; the same evaluations charged
            for name in ("fss", "p_star", "min_c_new", "c_fp_star", "fp_star_first",
                         "c_exp_next", "exhausted", "cycle", "pending"):  # fmt: skip
                assert getattr(s_last, name) == getattr(w_last, name), (name, s_last.cycle)
            assert s_cands == w_cands
            assert math.isclose(s_t, w_t, rel_tol=0, abs_tol=1e-9)
            if w_last.cycle > 0:
                charged = sum(r.cycle_time for r in s_reports)
                assert math.isclose(charged, w_last.cycle_time, rel_tol=1e-12, abs_tol=1e-9)

    @pytest.mark.parametrize(("p", "sigma", "origin"), CASES)
    def test_a_refinement_cycle_is_a_slice_per_candidate_and_its_reports_are_consistent(
        self, p: float, sigma: float, origin: float
    ) -> None:
        world = DEFAULT.world
        sliced = cycles(world, origin, belief_at(world, p, sigma), "sliced")
        for (before, _, _), (reports, _, _) in itertools.pairwise(sliced):
            opening = before[-1]  # the complete report the cycle starts from
            assert [r.cycle for r in reports] == [opening.cycle + 1] * len(reports)
            # one slice per candidate of the FSS at the cycle's start (FP*'s included)
            assert len(reports) == len(opening.fss)
            assert [r.pending for r in reports] == list(range(len(reports) - 1, -1, -1))
            previous = opening
            for r in reports:
                # out for good; C_FP* only falls; the rest of the cycle only shrinks
                assert set(r.fss) <= set(previous.fss)
                assert r.c_fp_star <= previous.c_fp_star + EPS
                assert r.fp_star_bracketed
                assert not r.exhausted or r.pending == 0
                previous = r
            final = set(reports[-1].fss)
            for r in reports[:-1]:
                # a candidate still in the finished FSS was in every partial one: the robot,
                # held behind the partial FSS, never passes a candidate that may be chosen
                assert final <= set(r.fss)
                assert r.c_exp_next > 0

    def order_after_cycle_0(
        self, p: float, robot: float, forecast: Forecast[float] | None = None
    ) -> tuple[CycleReport, list[float]]:
        """The shipped world at ``p`` from x0: the complete cycle-0 report and the order in
        which cycle 1 refines, the robot at ``robot`` when cycle 1 starts (moving on as
        ``forecast`` says, if given)."""
        world = DEFAULT.with_p_passable(p).world

        async def main() -> tuple[CycleReport, list[tuple[float, ...]]]:
            ep = SlicedPlanner(world, settings=SETTINGS).episode(world.x0, world.prior)
            report = await ep.__anext__()
            while report.pending:
                report = await ep.__anext__()
            opening = report
            ep.robot_moved(robot)
            if forecast is not None:
                ep.robot_heading(forecast)
            report = await ep.__anext__()
            while report.pending:
                report = await ep.__anext__()
            return opening, ep.refinement_order

        opening, order = run(main())
        return opening, list(order[0])

    def test_the_least_c_new_first_among_candidates_a_driving_robot_would_not_pass(
        self,
    ) -> None:
        # p 0.4: FSS {7.0, 7.5, 8.0}, C_new 71.43, 70.75, 71.03: the robot at x0 can pass none
        opening, order = self.order_after_cycle_0(0.4, 0.0)
        assert opening.fss == (7.0, 7.5, 8.0)
        assert order == [7.5, 8.0, 7.0]  # ascending C_new; p* first
        # p 0.1, the robot at 3.73 m (where cycle 0 leaves it): refining 4.0-5.5 m takes
        # longer than a robot driving on needs to pass them, so 6.0 m (the least C_new of
        # the rest) goes first, though p* is 5.0 m
        opening, order = self.order_after_cycle_0(0.1, 3.725)
        assert opening.p_star == 5.0
        assert order[0] == 6.0
        tau, v = SETTINGS.tau, DEFAULT.world.v_max
        assert v * tau * SETTINGS.n_bins * 10 > (5.5 - 3.725)  # 5.5 m: 80 evaluations, 4 s
        assert sorted(order) == list(opening.fss)

    @pytest.mark.parametrize(
        ("forecast", "first"),
        [
            (None, 6.0),  # not told: the robot drives on at v_max, as far as it can
            (Forecast(10.0, 0.5), 6.0),  # told the same: on to x* at v_max
            (Forecast(4.0, 0.5), 5.0),  # it stops at 4.0 m, before the FSS: p* first
            (Forecast.standing(), 5.0),
            (Forecast(3.0, 0.5), 5.0),  # it heads back: it passes nothing
            (Forecast(10.0, 0.05), 5.0),  # too slow to pass 4.0-5.5 m in their slices
        ],
    )
    def test_the_executives_forecast_says_which_candidates_the_robot_would_pass(
        self, forecast: Forecast[float] | None, first: float
    ) -> None:
        # p 0.1, the robot at 3.725 m (the test above): whether p* (5.0 m) goes first
        # depends only on whether the robot will pass the candidates before it
        opening, order = self.order_after_cycle_0(0.1, 3.725, forecast)
        assert opening.p_star == 5.0
        assert order[0] == first
        assert sorted(order) == list(opening.fss)

    def test_refine_must_be_sliced_or_whole(self) -> None:
        with pytest.raises(ValueError, match="refine must be sliced or whole"):
            SlicedPlanner(DEFAULT.world, settings=SETTINGS, refine="halves")  # type: ignore[arg-type]
