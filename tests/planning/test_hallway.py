"""The hallway without looking in the plans and the planner (docs/model.md section 10)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pacexec import PlannerSettings, World
from pacexec._clock import run
from pacexec._model.world import detour_cost
from pacexec._planning.episode import bound_evaluations, hallway_proven
from pacexec._planning.hiding.coarse import coarse_evaluations, hallway_holds
from pacexec._planning.optimal import optimal_plan
from pacexec._planning.planner import AnytimePlanner, run_to_exhaustion
from pacexec._planning.plans.forest import PlanForest, PlanHallway, PlanObservation
from pacexec._planning.plans.reference import reference_plan_cost, simulate_plan

from .sliced_support import SETTINGS, belief_at, sliced_cycle, whole_cycle

FREE = PlannerSettings(timing="none")


def hallway_leaves(node: PlanObservation | PlanHallway) -> int:
    if isinstance(node, PlanHallway):
        return 1
    if node.unknown is None or node.unknown.bins is None:
        return 0
    return sum(hallway_leaves(b.next) for b in node.unknown.bins)


class TestPlans:
    def test_a_state_takes_the_hallway_only_where_the_world_allows_it(self) -> None:
        allowed = World(p_passable=0.6, x0=4.0)
        forced = World(p_passable=0.6, x0=4.0, detour_now=False)
        s = PlannerSettings(n_grid=11, n_bins=4)
        counts, costs = {}, {}
        for world in (allowed, forced):
            forest = PlanForest(world, 4.0, world.prior, settings=s)
            for _ in range(3):
                forest.expand()
            counts[world.detour_now] = sum(
                hallway_leaves(forest.plan(c).root) for c in range(forest.n_candidates)
            )
            costs[world.detour_now] = forest.c_temp.copy()
        assert counts[True] > 0
        assert counts[False] == 0
        assert np.all(costs[True] <= costs[False] + 1e-9)  # one more choice never hurts

    def test_a_plan_with_hallway_leaves_costs_what_it_claims(self) -> None:
        world = World(p_passable=0.6, x0=4.0)
        forest = PlanForest(world, 4.0, world.prior, settings=PlannerSettings(n_grid=11))
        for _ in range(2):
            forest.expand()
        c = int(np.argmin(forest.c_temp))
        plan = forest.plan(c)
        assert hallway_leaves(plan.root) > 0
        assert reference_plan_cost(world, plan) == pytest.approx(plan.cost, rel=1e-9)
        missions = simulate_plan(world, plan, np.random.default_rng(5), 200_000)
        half_width = 1.96 * missions.std() / math.sqrt(missions.size)
        # the K-bin claim is an approximation of the plan's true cost: within 0.2 %
        assert abs(missions.mean() - plan.cost) <= half_width + 0.002 * plan.cost


class TestThePlanner:
    def test_at_p_0_1_of_the_model_world_fp_star_is_the_hallway_at_once(self) -> None:
        world = World(p_passable=0.1)
        reports, ep = run_to_exhaustion(AnytimePlanner(world, settings=FREE), 0.0, world.prior)
        last = reports[-1]
        assert last.fp_star_hallway
        assert last.fss == ()
        assert last.c_fp_star == pytest.approx(world.l_detour / world.v_max)
        assert isinstance(ep.incumbent().root, PlanHallway)

    def test_the_forced_look_never_reports_it(self) -> None:
        world = World(p_passable=0.1, detour_now=False)
        coarse = PlannerSettings(timing="none", n_grid=11)  # the 21-point exhaustion: 4 s
        reports, ep = run_to_exhaustion(AnytimePlanner(world, settings=coarse), 0.0, world.prior)
        assert not any(r.fp_star_hallway for r in reports)
        assert isinstance(ep.incumbent().root, PlanObservation)

    def test_its_cost_counts_from_the_origin_and_rises_as_the_robot_drives_on(self) -> None:
        world = World(p_passable=0.1)
        planner = AnytimePlanner(world, settings=FREE)

        async def main() -> tuple[float, float]:
            ep = planner.episode(0.0, world.prior)
            ep.robot_moved(2.0)  # a robot that drove on, against the strict criterion
            first = await ep.__anext__()
            return first.c_fp_star, first.fp_star_first

        c_fp, first = run(main())
        moved = 2.0 / world.v_max + float(detour_cost(world, 2.0))
        # FP* is the cheaper of the hallway from 2 m (counted from 0 m) and the plans that look
        assert c_fp <= moved + 1e-9
        assert first >= 2.0

    @pytest.mark.parametrize("p", [0.1, 0.25, 0.4, 0.8])
    def test_exhausted_it_comes_within_half_a_percent_of_the_optimum(self, p: float) -> None:
        world = World(p_passable=p, x0=5.0)  # scenarios/default.yaml's world
        reports, _ = run_to_exhaustion(AnytimePlanner(world, settings=FREE), 5.0, world.prior)
        optimum = optimal_plan(
            world, settings=FREE, estimate_error=False, forced_look=False
        ).optimal_cost
        assert reports[-1].c_fp_star <= optimum * 1.005
        assert reports[-1].c_fp_star >= optimum * (1.0 - 1e-4)


class TestSlicedFirstCycle:
    @pytest.mark.parametrize(
        ("p", "sigma", "origin"),
        [(0.05, 0.2, 0.0), (0.5, 0.2, 0.0), (0.2, 0.08, 5.0), (0.7, 0.03, 8.0)],
    )
    def test_the_finished_sliced_cycle_equals_the_whole_one_with_the_hallway(
        self, p: float, sigma: float, origin: float
    ) -> None:
        world = World(p_passable=0.4)  # the model page's world, the hallway allowed
        belief = belief_at(world, p, sigma)
        whole, _, ep_w, _ = whole_cycle(world, origin, belief)
        slices, _, ep_s, _, _ = sliced_cycle(world, origin, belief)
        last = slices[-1]
        for name in ("fss", "p_star", "min_c_new", "c_fp_star", "fp_star_first",
                     "fp_star_hallway", "c_exp_next", "exhausted"):  # fmt: skip
            assert getattr(last, name) == getattr(whole, name), name
        assert ep_s.candidates() == ep_w.candidates()
        assert ep_s.incumbent() == ep_w.incumbent()

    def test_while_the_hallway_holds_the_coarse_pass_runs_in_the_first_slice(self) -> None:
        # scenarios/default.yaml's world at p 0.1: the hallway now (60 s) beats x*'s feasible
        # plan, so no look has freed the robot yet and the guess is needed at once
        world = World(p_passable=0.4, x0=5.0)
        belief = belief_at(world, 0.1, 0.2)
        space = world.candidate_space(SETTINGS.n_grid)
        assert hallway_holds(world, space, world.x0, belief)
        slices, *_ = sliced_cycle(world, world.x0, belief)
        n_noisy = space.first_looks(world.x0).size - 1
        first = SETTINGS.tau * (SETTINGS.n_bins + coarse_evaluations(SETTINGS, n_noisy))
        assert slices[0].cycle_time == pytest.approx(first)
        assert slices[0].fp_star_hallway
        assert not slices[0].fp_star_bracketed  # the likely incumbent is not evaluated yet
        # the second slice evaluates it; it does not beat the hallway, and that settles
        # whether a look still can, without bracketing the best look
        assert slices[1].fp_star_hallway
        assert slices[1].fp_star_bracketed
        assert slices[1].cycle_time == pytest.approx(SETTINGS.tau * SETTINGS.n_bins)

    def test_where_x_star_s_plan_beats_the_hallway_the_coarse_pass_waits(self) -> None:
        world = World(p_passable=0.4, x0=5.0)
        belief = belief_at(world, 0.9, 0.2)
        assert not hallway_holds(world, world.candidate_space(SETTINGS.n_grid), 5.0, belief)
        slices, *_ = sliced_cycle(world, 5.0, belief)
        assert slices[0].cycle_time == pytest.approx(SETTINGS.tau * SETTINGS.n_bins)

    def test_the_forced_look_never_holds_the_robot_for_the_hallway(self) -> None:
        world = World(p_passable=0.4, x0=5.0, detour_now=False)
        belief = belief_at(world, 0.05, 0.2)
        assert not hallway_holds(world, world.candidate_space(SETTINGS.n_grid), 5.0, belief)


class TestTheClairvoyantBound:
    """The hallway proven before anything is evaluated (episode.hallway_proven)."""

    @staticmethod
    def proven(world: World, p: float) -> bool:
        belief = belief_at(world, p, world.sigma0)
        space = world.candidate_space(SETTINGS.n_grid)
        return hallway_proven(world, space, world.x0, belief)

    def test_in_the_default_world_it_proves_the_hallway_at_p_0_05_and_not_at_0_1(self) -> None:
        # the least bound is 62 - 39 p s there (at x0): below 60 s from p 0.0513
        world = World(p_passable=0.4, x0=5.0)
        assert self.proven(world, 0.05)
        assert not self.proven(world, 0.1)
        assert not self.proven(World(p_passable=0.4, x0=5.0, detour_now=False), 0.05)

    @pytest.mark.parametrize("p", [0.02, 0.05])
    def test_where_it_holds_the_optimum_is_the_hallway(self, p: float) -> None:
        world = World(p_passable=p, x0=5.0)
        assert self.proven(world, p)
        optimum = optimal_plan(world, settings=FREE, estimate_error=False, forced_look=False)
        assert optimum.optimal_cost == pytest.approx(world.l_detour / world.v_max, rel=1e-9)

    def test_a_proven_episode_reports_the_hallway_at_once_for_one_pass_of_the_bound(
        self,
    ) -> None:
        world = World(p_passable=0.05, x0=5.0)
        n = world.candidate_space(SETTINGS.n_grid).first_looks(world.x0).size
        charge = SETTINGS.tau * bound_evaluations(SETTINGS, n)
        slices, *_ = sliced_cycle(world, world.x0, world.prior)
        whole, second, _, _ = whole_cycle(world, world.x0, world.prior)
        for report in (slices[0], whole):
            assert report.fp_star_hallway
            assert report.fss == ()
            assert report.exhausted
            assert report.cycle_time == pytest.approx(charge)
        assert len(slices) == 1
        assert second is None
