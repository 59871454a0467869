"""The sliced first cycle (model page, section 7): exactly the whole cycle 0, in slices."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from pacexec._clock import run
from pacexec._planning.hiding.coarse import coarse_incumbent
from pacexec._planning.hiding.slicing import SlicedPlanner
from pacexec._planning.report import CycleReport

from .sliced_support import (
    CASES,
    DEFAULT,
    EPS,
    GRID,
    SETTINGS,
    belief_at,
    sliced_cycle,
    whole_cycle,
)


class TestSlicedFirstCycle:
    @pytest.mark.parametrize(("p", "sigma", "origin"), CASES)
    def test_the_finished_sliced_cycle_equals_the_whole_one(
        self, p: float, sigma: float, origin: float
    ) -> None:
        world = DEFAULT.world
        belief = belief_at(world, p, sigma)
        whole, whole_next, ep_w, t_whole = whole_cycle(world, origin, belief)
        slices, sliced_next, ep_s, t_sliced, _ = sliced_cycle(world, origin, belief)
        last = slices[-1]
        fields = ("fss", "p_star", "min_c_new", "c_fp_star", "fp_star_first", "c_exp_next")
        for name in (*fields, "exhausted", "cycle", "origin"):
            assert getattr(last, name) == getattr(whole, name), name
        assert ep_s.candidates() == ep_w.candidates()
        assert ep_s.incumbent() == ep_w.incumbent()
        # the same evaluations charged: K x candidates in all
        assert math.isclose(t_sliced, t_whole, rel_tol=0, abs_tol=1e-9)
        assert math.isclose(sum(r.cycle_time for r in slices), whole.cycle_time, abs_tol=1e-9)
        n = int(np.count_nonzero(origin - EPS <= GRID))
        assert len(slices) == n - 1  # one candidate a slice (x* needs no slice of its own)
        # ~0.5 s a slice: K evaluations, the second one + the coarse pass, the last one +
        # what is left of x*'s budget
        assert all(r.cycle_time <= 0.55 + EPS for r in slices[:-1])
        assert slices[-1].cycle_time <= 2 * SETTINGS.tau * SETTINGS.n_bins + EPS
        assert sorted(ep_s.order) == sorted(GRID[origin - EPS <= GRID][:-1])
        # and the refinement that follows is the same too
        assert (sliced_next is None) == (whole_next is None)
        if sliced_next is not None and whole_next is not None:
            for name in (*fields, "exhausted", "cycle"):
                assert getattr(sliced_next, name) == getattr(whole_next, name), name

    @pytest.mark.parametrize(("p", "sigma", "origin"), CASES[::2])
    def test_a_robot_advancing_between_slices_ends_with_the_same_fss(
        self, p: float, sigma: float, origin: float
    ) -> None:
        world = DEFAULT.world
        belief = belief_at(world, p, sigma)
        whole, _, _, _ = whole_cycle(world, origin, belief)
        slices, _, _, _, positions = sliced_cycle(world, origin, belief, advance=True)
        last = slices[-1]
        assert (last.fss, last.fp_star_first, last.c_fp_star) == (
            whole.fss,
            whole.fp_star_first,
            whole.c_fp_star,
        )
        # the robot never passed a point of the final FSS nor FP*
        assert positions[-1] <= min((*whole.fss, whole.fp_star_first)) + EPS

    @pytest.mark.parametrize(("p", "sigma", "origin"), CASES)
    def test_partial_reports_are_monotone_and_consistent(
        self, p: float, sigma: float, origin: float
    ) -> None:
        world = DEFAULT.world
        slices, _, _, _, _ = sliced_cycle(world, origin, belief_at(world, p, sigma))
        for before, after in itertools.pairwise(slices):
            assert set(after.fss) <= set(before.fss)  # out for good
            assert after.c_fp_star <= before.c_fp_star  # C_FP* only falls
            assert after.pending == before.pending - 1
        for r in slices[:-1]:
            assert r.pending > 0
            assert not r.exhausted
            # the rest of cycle 0: the pending candidates and what is left of x*'s budget
            rest = SETTINGS.tau * SETTINGS.n_bins * r.pending
            assert rest - EPS <= r.c_exp_next <= rest + SETTINGS.tau * SETTINGS.n_bins + EPS
        assert slices[-1].pending == 0
        assert slices[-1].fp_star_bracketed

    @pytest.mark.parametrize(("p", "sigma", "origin"), CASES)
    def test_a_bracketed_fp_star_is_the_finished_cycles_fp_star(
        self, p: float, sigma: float, origin: float
    ) -> None:
        # What makes a mid-cycle commit (slice-2-b) safe: C_temp is unimodal along the grid.
        world = DEFAULT.world
        slices, _, _, _, _ = sliced_cycle(world, origin, belief_at(world, p, sigma))
        final = slices[-1].fp_star_first
        assert all(r.fp_star_first == final for r in slices if r.fp_star_bracketed)

    def test_the_coarse_pass_finds_the_incumbent_nearly_always(self) -> None:
        world = DEFAULT.world
        rng = np.random.default_rng(3)
        off = []
        for _ in range(200):
            belief = belief_at(world, rng.uniform(0.02, 0.98), rng.uniform(0.02, 0.2))
            origin = float(GRID[rng.integers(0, 19)])
            first, _, _, _ = whole_cycle(world, origin, belief)
            exact = first.fp_star_first
            step = float(GRID[1] - GRID[0])
            space = world.candidate_space(SETTINGS.n_grid)
            guess = space.point(coarse_incumbent(world, space, origin, belief))
            off.append(round(abs(guess - exact) / step))
        assert max(off) <= 1
        assert np.mean(np.array(off) == 0) >= 0.9

    def test_nearest_first_evaluates_in_ascending_x(self) -> None:
        world = DEFAULT.world
        _, _, ep, _, _ = sliced_cycle(world, 0.0, world.prior, guess="nearest")
        assert ep.order == sorted(ep.order)


class TestConfirmVariant:
    def test_likely_confirms_fp_star_once_the_likely_incumbent_is_evaluated(self) -> None:
        world = DEFAULT.world
        belief = belief_at(world, 0.2, 0.2)

        async def main(confirm: str) -> list[CycleReport]:
            planner = SlicedPlanner(world, settings=SETTINGS, confirm=confirm)  # type: ignore[arg-type]
            ep = planner.episode(0.0, belief)
            out = [await ep.__anext__()]
            while out[-1].pending:
                out.append(await ep.__anext__())
            return out

        strict, likely = run(main("bracket")), run(main("likely"))
        # the same slices, the same finished cycle; only the flag comes sooner
        assert [r.fss for r in strict] == [r.fss for r in likely]
        assert likely[1].fp_star_bracketed  # own point, then the coarse pass's incumbent
        assert not strict[1].fp_star_bracketed
        first = next(i for i, r in enumerate(strict) if r.fp_star_bracketed)
        assert first > 1
        assert likely[1].fp_star_first == strict[-1].fp_star_first
        with pytest.raises(ValueError, match="confirm"):
            SlicedPlanner(world, confirm="maybe")  # type: ignore[arg-type]
