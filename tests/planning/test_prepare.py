"""Planning while acting (model page, section 7): prepared hints change the order of a sliced
cycle 0, never its result; the preparation covers FP*'s unknown bins."""

from __future__ import annotations

import asyncio
import math

import pytest

from pacexec._clock import run
from pacexec._planning.hiding.prepare import Preparation
from pacexec._planning.hiding.slicing import SlicedPlanner
from pacexec._planning.planner import AnytimeEpisode
from pacexec._planning.plans.forest import PlanObservation

from .sliced_support import CASES, DEFAULT, GRID, SETTINGS, belief_at, sliced_cycle, whole_cycle


class TestPreparedEpisodes:
    @pytest.mark.parametrize(("p", "sigma", "origin"), CASES)
    def test_a_hint_changes_the_order_never_the_result(
        self, p: float, sigma: float, origin: float
    ) -> None:
        world = DEFAULT.world
        belief = belief_at(world, p, sigma)
        plain, plain_next, ep_plain, t_plain, _ = sliced_cycle(world, origin, belief)
        for hint in (origin, 9.5, float(GRID[-4])):
            hinted, hinted_next, ep_hint, t_hint, _ = sliced_cycle(world, origin, belief, hint=hint)
            a, b = plain[-1], hinted[-1]
            for name in ("fss", "p_star", "min_c_new", "c_fp_star", "fp_star_first"):
                assert getattr(a, name) == getattr(b, name), name
            assert ep_hint.candidates() == ep_plain.candidates()
            assert (plain_next is None) == (hinted_next is None)
            if plain_next is not None and hinted_next is not None:
                assert plain_next.fss == hinted_next.fss
                assert plain_next.c_fp_star == hinted_next.c_fp_star
            # without the coarse pass the hinted cycle charges the same evaluations
            assert math.isclose(t_hint, t_plain, abs_tol=1e-9)

    def test_the_preparation_covers_fp_stars_unknown_bins(self) -> None:
        world = DEFAULT.world
        planner = SlicedPlanner(world, settings=SETTINGS)
        _, _, ep, _ = whole_cycle(world, 0.0, world.prior)
        # FP*'s unknown outcome after cycle 1 is expanded: its bins' next points come free
        expanded = Preparation.of(planner, ep.incumbent())
        assert expanded is not None
        assert all(b.guess is not None for b in expanded.bins)

        async def cycle0() -> AnytimeEpisode:
            episode = planner.episode(0.0, world.prior, hint=9.0)
            while (await episode.__anext__()).pending:
                pass
            return episode

        ep0 = run(cycle0())
        prep = Preparation.of(planner, ep0.incumbent())
        assert prep is not None
        root = ep0.incumbent().root
        assert isinstance(root, PlanObservation)
        unknown = root.unknown
        assert unknown is not None
        assert len(prep.bins) == SETTINGS.n_bins
        assert math.isclose(sum(b.probability for b in prep.bins), 1.0, abs_tol=1e-9)
        assert prep.bins[0].z_lo == unknown.z_lo
        assert prep.bins[-1].z_hi == unknown.z_hi

        async def main() -> float:
            await prep.run()
            return asyncio.get_running_loop().time()

        elapsed = run(main())
        assert all(b.guess is not None for b in prep.bins)
        assert math.isclose(elapsed, prep.charged, abs_tol=1e-9)  # every second charged
        assert prep.evaluations > 0
        assert prep.order == sorted(
            range(SETTINGS.n_bins), key=lambda j: (-prep.bins[j].probability, j)
        )
        z = 0.5 * (prep.bins[2].z_lo + prep.bins[2].z_hi)
        assert prep.hint(prep.x, z) == prep.bins[2].guess
        assert prep.hint(prep.x + 0.5, z) is None

    def test_the_preparation_sees_fp_star_as_reported_not_the_cycle_in_flight(self) -> None:
        # On the virtual clock a cycle's work runs when the cycle starts; until its time is
        # charged nothing of it may reach the preparation. (A whole cycle 1, which expands
        # FP* itself; a sliced one starts with p*, here another candidate.)
        world = DEFAULT.world
        planner = SlicedPlanner(world, settings=SETTINGS, refine="whole")

        async def main() -> tuple[object, object, object]:
            ep = planner.episode(0.0, world.prior, hint=9.0)
            while (await ep.__anext__()).pending:
                pass
            reported = ep.fp_star_plan
            in_flight = asyncio.ensure_future(ep.__anext__())  # cycle 1: expands at once
            await asyncio.sleep(0)
            during, live = ep.fp_star_plan, ep.incumbent()
            await in_flight
            return reported, during, live

        reported, during, live = run(main())
        assert during is reported
        assert live != reported  # the forest already holds cycle 1's expansion
        prep = planner.preparation(type("E", (), {})())
        assert prep is None  # not one of its episodes
