"""Specification of the plan trees (model page, section 2), checked against a slow oracle."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pacexec._model import (
    Belief,
    World,
    feasible_cost,
    improvement_upper_bound,
    outcomes,
    posterior,
    prob_passable,
)
from pacexec._planning import PlanForest, PlannerSettings
from pacexec._planning.plans.forest import PlanHallway, PlanObservation
from pacexec._planning.plans.kernel import informed_cost
from pacexec._planning.plans.reference import (
    reference_candidate_costs,
    reference_plan_cost,
    simulate_plan,
)
from pacexec._planning.predictor import UpperBoundPredictor

#: Scenarios the vectorised trees are checked on against the recursive reference.
SCENARIOS = [
    pytest.param(
        World(p_passable=0.1), PlannerSettings(n_grid=11, n_bins=4), 0.0, None, id="p0.1-grid11-K4"
    ),
    pytest.param(
        World(p_passable=0.4), PlannerSettings(n_grid=11, n_bins=6), 0.0, None, id="p0.4-grid11-K6"
    ),
    pytest.param(
        World(p_passable=0.8), PlannerSettings(n_grid=13, n_bins=5), 0.0, None, id="p0.8-grid13-K5"
    ),
    pytest.param(
        World(p_passable=0.3, vision_n=1.0, vision_a=0.02),
        PlannerSettings(n_grid=15, n_bins=3),
        3.0,
        Belief(0.66, 0.08),
        id="n1-from-3m-posterior",
    ),
    pytest.param(
        World(p_passable=0.5, sigma0=0.35, t_obs=1.0, l_detour=45.0),
        PlannerSettings(n_grid=9, n_bins=8),
        1.25,
        None,
        id="off-grid-origin",
    ),
]


def looked(node: PlanObservation | PlanHallway) -> PlanObservation:
    """``node``, which the test knows to be an observation (a candidate's root is one)."""
    assert isinstance(node, PlanObservation)
    return node


#: Alternatives kept and refined, small enough for the recursive reference (fast tests).
ALT: dict[str, Any] = {"predictor": UpperBoundPredictor(0.2), "min_gain": 1e-4}
#: Greedy trees: every bin state keeps only its best next point, chosen once.
GREEDY: dict[str, Any] = {"predictor": UpperBoundPredictor(0.0)}


def worlds() -> st.SearchStrategy[World]:
    """Scenario parameters around the model page's defaults."""
    return st.builds(
        World,
        p_passable=st.floats(0.05, 0.95),
        sigma0=st.floats(0.05, 0.4),
        vision_a=st.floats(0.003, 0.04),
        vision_n=st.sampled_from([1.0, 2.0]),
        t_obs=st.floats(1.0, 4.0),
        l_detour=st.floats(20.0, 50.0),
    )


def planner_settings(min_bins: int = 2) -> st.SearchStrategy[PlannerSettings]:
    """Grids of 5 to 21 points, with K >= ``min_bins``."""
    return st.builds(PlannerSettings, n_grid=st.integers(5, 21), n_bins=st.integers(min_bins, 10))


class TestCandidates:
    def test_candidates_are_the_grid_points_at_or_ahead_of_the_origin(self) -> None:
        w, s = World(), PlannerSettings(n_grid=11)
        assert PlanForest(w, 3.0, w.prior, settings=s).cand_x.tolist() == [3, 4, 5, 6, 7, 8, 9, 10]
        assert PlanForest(w, 3.5, w.prior, settings=s).cand_x.tolist() == [4, 5, 6, 7, 8, 9, 10]

    def test_the_last_candidate_is_the_roots_feasible_plan(self) -> None:
        w = World(p_passable=0.25)
        forest = PlanForest(w, 2.0, w.prior)
        p = prob_passable(w, w.prior.mu, w.prior.sigma)
        assert forest.c_temp[-1] == pytest.approx(float(feasible_cost(w, 2.0, p)), rel=1e-14)
        assert forest.f_root == forest.c_temp[-1]

    def test_with_the_hallway_an_open_node_costs_no_more_than_without(self) -> None:
        # each bin goes on to x* or takes the hallway, whichever is cheaper (model section 10)
        settings = PlannerSettings(n_bins=8)
        allowed, forced = World(p_passable=0.4), World(p_passable=0.4, detour_now=False)
        with_it = PlanForest(allowed, 0.0, allowed.prior, settings=settings)
        without = PlanForest(forced, 0.0, forced.prior, settings=settings)
        assert np.all(with_it.c_temp <= without.c_temp + 1e-12)
        assert np.any(with_it.c_temp < without.c_temp - 1e-6)
        assert with_it.c_temp[-1] == without.c_temp[-1]  # x*'s plan: one exact look

    def test_an_open_nodes_f_is_the_weighted_sum_of_its_bins_feasible_plans(self) -> None:
        w = World(p_passable=0.4, detour_now=False)  # F is linear in p without the hallway
        forest = PlanForest(w, 0.0, w.prior, settings=PlannerSettings(n_bins=8))
        _, reach, dc_ub, _, p_bar = forest.frontier()
        oc = outcomes(w, w.prior.mu, w.prior.sigma, forest.cand_x[:-1])
        assert reach == pytest.approx(oc.p_unknown, rel=1e-12)
        # p_bar lies inside the unknown band's probabilities and dC_ub is the page's formula
        assert np.all((p_bar > 0.02) & (p_bar < 0.98))
        expected = improvement_upper_bound(w, forest.cand_x[:-1], p_bar)
        assert dc_ub == pytest.approx(expected, rel=1e-12)

    def test_the_bins_posteriors_follow_the_world_model(self) -> None:
        w = World(p_passable=0.4)
        forest = PlanForest(w, 0.0, w.prior, settings=PlannerSettings(n_bins=4, n_grid=11))
        forest.expand()
        plan = forest.plan(5)  # first observation at 5 m
        un = looked(plan.root).unknown
        assert un is not None
        assert un.bins is not None
        oc = outcomes(w, w.prior.mu, w.prior.sigma, 5.0)
        assert (un.z_lo, un.z_hi) == pytest.approx((float(oc.z_lo), float(oc.z_hi)), rel=1e-12)
        edges = np.linspace(un.z_lo, un.z_hi, 5)
        for j, b in enumerate(un.bins):
            mu_lo, _ = posterior(w.prior.mu, w.prior.sigma, edges[j], 5**2 * 0.01)
            mu_hi, s1 = posterior(w.prior.mu, w.prior.sigma, edges[j + 1], 5**2 * 0.01)
            assert float(mu_lo) < b.belief.mu < float(mu_hi)
            assert b.belief.sigma == pytest.approx(float(s1), rel=1e-12)
        assert math.fsum(b.probability for b in un.bins) == pytest.approx(1.0, rel=1e-12)


class TestReference:
    @pytest.mark.parametrize("rule", [ALT, GREEDY], ids=["revised", "greedy"])
    @pytest.mark.parametrize(("world", "plan_settings", "origin", "belief"), SCENARIOS)
    def test_c_temp_of_every_candidate_matches_the_recursive_evaluator_for_four_steps(
        self,
        world: World,
        plan_settings: PlannerSettings,
        origin: float,
        belief: Belief | None,
        rule: dict[str, Any],
    ) -> None:
        b = world.prior if belief is None else belief
        forest = PlanForest(world, origin, b, settings=plan_settings, **rule)
        history = [forest.c_temp.copy()]
        for _ in range(4):
            forest.expand()
            history.append(forest.c_temp.copy())
        ours = np.array(history)
        for c, index in enumerate(forest.cand_index):
            ref = reference_candidate_costs(
                world, origin, b.mu, b.sigma, int(index), 4, settings=plan_settings, **rule
            )
            assert ours[:, c] == pytest.approx(ref, rel=1e-9, abs=0.0)

    @pytest.mark.parametrize(("world", "plan_settings", "origin", "belief"), SCENARIOS)
    def test_exported_plans_evaluate_to_their_claimed_cost(
        self, world: World, plan_settings: PlannerSettings, origin: float, belief: Belief | None
    ) -> None:
        b = world.prior if belief is None else belief
        forest = PlanForest(world, origin, b, settings=plan_settings, **ALT)
        forest.expand()
        forest.expand(forest.cand_x >= world.x_star / 2)  # refine only some candidates
        forest.expand()
        for c in range(forest.n_candidates):
            plan = forest.plan(c)
            assert plan.cost == pytest.approx(
                reference_plan_cost(world, plan, plan_settings), rel=1e-9
            )

    def test_the_default_world_matches_the_evaluator_for_four_steps(self) -> None:
        world = World(p_passable=0.25)
        s = PlannerSettings(min_reach=1e-4)
        forest = PlanForest(world, 0.0, world.prior, settings=s, **ALT)
        history = [forest.c_temp.copy()]
        for _ in range(4):
            forest.expand()
            history.append(forest.c_temp.copy())
        for c in (0, 7, 13, 17, 19, 20):
            ref = reference_candidate_costs(
                world, 0.0, world.prior.mu, world.prior.sigma, c, 4, settings=s, **ALT
            )
            assert np.array(history)[:, c] == pytest.approx(ref, rel=1e-9, abs=0.0)

    @pytest.mark.parametrize(("world", "plan_settings", "origin", "belief"), SCENARIOS)
    def test_the_scenarios_revise_choices_and_look_again_in_place(
        self, world: World, plan_settings: PlannerSettings, origin: float, belief: Belief | None
    ) -> None:
        """The reference checks above cover revision: choices do change in these scenarios."""
        b = world.prior if belief is None else belief
        forest = PlanForest(world, origin, b, settings=plan_settings, **ALT)
        revised = 0
        for _ in range(4):
            before = forest._states.choice.copy()
            forest.expand()
            revised += int(np.sum(forest._states.choice[: before.size] != before))
        assert revised > 0

    def test_plans_look_again_in_place(self) -> None:
        world = World(p_passable=0.1)
        forest = PlanForest(
            world, 0.0, world.prior, settings=PlannerSettings(n_grid=11, n_bins=4), **ALT
        )
        for _ in range(3):
            forest.expand()

        def in_place(node: PlanObservation | PlanHallway) -> int:
            if isinstance(node, PlanHallway) or node.unknown is None or node.unknown.bins is None:
                return 0
            return sum(int(b.next.x == node.x) + in_place(b.next) for b in node.unknown.bins)

        assert sum(in_place(forest.plan(c).root) for c in range(forest.n_candidates)) > 0


class TestExpansion:
    def test_expanding_costs_k_evaluations_per_grid_point_in_x_to_x_star(self) -> None:
        w, s = World(), PlannerSettings(n_grid=21, n_bins=8)
        forest = PlanForest(w, 0.0, w.prior, settings=s)
        xi = forest.cand_index[:-1]
        expected = 8 * sum(21 - int(i) for i in xi)  # x itself (a look in place) to x*
        assert forest.evaluations() == expected
        assert forest.expand().evaluations == expected

    def test_a_node_next_to_x_star_can_look_again_in_place_or_go_to_x_star(self) -> None:
        w, s = World(p_passable=0.4), PlannerSettings(n_grid=11)
        forest = PlanForest(w, 9.0, w.prior, settings=s, **GREEDY)
        before = forest.c_temp.copy()
        assert forest.evaluations() == 2 * s.n_bins
        rec = forest.expand()
        assert rec.improvement[0] >= 0.0
        assert np.all(forest.c_temp <= before)
        root = looked(forest.plan(0).root)
        assert root.unknown is not None
        assert root.unknown.bins is not None
        assert {b.next.x for b in root.unknown.bins} <= {9.0, 10.0}

    def test_nodes_below_min_reach_stay_closed_with_their_feasible_plan(self) -> None:
        w = World(p_passable=0.4)
        full = PlanForest(w, 0.0, w.prior)
        _, reach, _, _, _ = full.frontier()
        forest = PlanForest(w, 0.0, w.prior, settings=PlannerSettings(min_reach=0.5))
        closed = np.append(reach < 0.5, True)  # x* has no open node at all
        assert closed.any()
        assert not closed.all()
        assert np.all((forest.open_counts() == 0) == closed)
        before = forest.c_temp.copy()
        forest.expand()
        assert forest.c_temp[closed].tolist() == before[closed].tolist()
        assert np.all(forest.c_temp[~closed] < before[~closed])

    def test_refinement_ends_when_no_open_node_is_left(self) -> None:
        w = World(p_passable=0.25)
        forest = PlanForest(w, 0.0, w.prior)
        steps = 0
        while forest.open_counts().sum():
            forest.expand()
            steps += 1
        assert 3 <= steps <= 20
        assert np.all(forest.c_temp <= forest.f_root + 1e-9)

    @settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(world=worlds(), plan_settings=planner_settings(), origin_frac=st.floats(0.0, 0.9))
    def test_expansion_never_increases_a_cost_and_improves_within_the_bound(
        self, world: World, plan_settings: PlannerSettings, origin_frac: float
    ) -> None:
        """dC_ub bounds the improvement only while observing costs time: the model pays a
        classification's outcome, so with t_obs -> 0 a plan can beat "perfect information"
        (measured: improvement 0.12 s above dC_ub at t_obs = 0, p = 0.91); t_obs >= 1 here."""
        origin = world.x0 + origin_frac * (world.x_star - world.x0)
        forest = PlanForest(world, origin, world.prior, settings=plan_settings)
        for _ in range(3):
            before = forest.c_temp.copy()
            rec = forest.expand()
            assert np.all(forest.c_temp <= before)
            assert np.all(rec.improvement >= 0.0)
            assert np.all(rec.improvement <= rec.dc_ub * (1 + 1e-9) + 1e-12)


class TestRevision:
    @settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(
        world=worlds(), plan_settings=planner_settings(min_bins=3), origin_frac=st.floats(0.0, 0.8)
    )
    def test_revision_never_raises_a_cost(
        self, world: World, plan_settings: PlannerSettings, origin_frac: float
    ) -> None:
        """Every candidate's C_temp, every node's cost and every bin state's value only fall
        when choices are revised, and the best plan evaluates to what it claims."""
        origin = world.x0 + origin_frac * (world.x_star - world.x0)
        forest = PlanForest(world, origin, world.prior, settings=plan_settings, **ALT)
        for _ in range(4):
            c_temp = forest.c_temp.copy()
            cost = forest._nodes.cost.copy()
            value = forest._states.value.copy()
            forest.expand()
            assert np.all(forest.c_temp <= c_temp)
            assert np.all(forest._nodes.cost[: cost.size] <= cost)
            assert np.all(forest._states.value[: value.size] <= value)
        best = int(np.argmin(forest.c_temp))
        plan = forest.plan(best)
        assert reference_plan_cost(world, plan, plan_settings) == pytest.approx(plan.cost, rel=1e-9)

    def test_refining_only_some_candidates_leaves_the_others_alone(self) -> None:
        w, s = World(p_passable=0.25), PlannerSettings(n_grid=11, n_bins=4)
        forest = PlanForest(w, 0.0, w.prior, settings=s, **ALT)
        forest.expand()
        before = forest.c_temp.copy()
        chosen = forest.cand_x <= 5.0
        forest.expand(chosen)
        assert forest.c_temp[~chosen].tolist() == before[~chosen].tolist()
        assert np.all(forest.c_temp[chosen] <= before[chosen])

    def test_the_node_guard_stops_expansion_and_keeps_plans_valid(self) -> None:
        # the forced look: with the hallway allowed, p 0.25 keeps a tree of 41 nodes
        w = World(p_passable=0.25, detour_now=False)
        s = PlannerSettings(n_grid=11, n_bins=4)
        forest = PlanForest(w, 0.0, w.prior, settings=s, max_nodes=300, **ALT)
        steps = 0
        while forest.open_counts().sum() and steps < 50:
            forest.expand()
            steps += 1
        assert forest.open_counts().sum() == 0
        assert 300 <= forest._nodes.cand.size < 300 + 2_000
        for c in range(forest.n_candidates):
            plan = forest.plan(c)
            assert plan.cost == pytest.approx(reference_plan_cost(w, plan, s), rel=1e-9)

    def test_predicted_improvement_counts_the_plan_and_its_alternatives(self) -> None:
        w = World(p_passable=0.1)
        forest = PlanForest(w, 0.0, w.prior, settings=PlannerSettings(n_grid=11, n_bins=4), **ALT)
        forest.expand()
        cand, reach, dc_ub, sigma2, p = forest.frontier()
        plan_only = np.bincount(
            cand,
            weights=reach * ALT["predictor"].predict(dc_ub, sigma2, p),
            minlength=forest.n_candidates,
        )
        dc = forest.predicted_improvement()
        assert np.all(dc >= plan_only - 1e-12)
        assert np.any(dc > plan_only + 1e-9)  # alternatives may gain more
        some = forest.cand_x < 4.0
        assert forest.predicted_improvement(some)[~some].tolist() == [0.0] * int((~some).sum())


class TestSafeKill:
    """``PlanForest(safe_kill=True)``: an alternative dies only when a lower bound of its cost
    (:func:`informed_cost`: the gate's truth known at its point) cannot beat its state's
    best."""

    @settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(world=worlds(), plan_settings=planner_settings(min_bins=3))
    def test_every_nodes_bound_stays_at_or_below_its_cost(
        self, world: World, plan_settings: PlannerSettings
    ) -> None:
        """A node's cost is what a plan from it achieves, never below the best any plan can;
        a bound above it would not be a lower bound."""
        forest = PlanForest(
            world, world.x0, world.prior, settings=plan_settings, safe_kill=True, **ALT
        )
        for _ in range(4):
            nodes = forest._nodes
            floor = informed_cost(forest._t, nodes.xi, nodes.p_bar)
            assert np.all(floor <= nodes.cost + 1e-9 * np.abs(nodes.cost))
            forest.expand()

    @pytest.mark.parametrize("p", [0.1, 0.25, 0.4])
    def test_it_keeps_every_alternative_the_predicted_rule_keeps(self, p: float) -> None:
        w = World(p_passable=p, detour_now=False)
        s = PlannerSettings(n_grid=11, n_bins=4)
        predicted = PlanForest(w, 0.0, w.prior, settings=s, **ALT)
        safe = PlanForest(w, 0.0, w.prior, settings=s, safe_kill=True, **ALT)
        predicted.expand()
        safe.expand()
        # the first expansion creates the same states in the same order: compare per state
        kept = np.bincount(predicted._alts.state, minlength=predicted._states.node.size)
        kept_safe = np.bincount(safe._alts.state, minlength=safe._states.node.size)
        assert kept.size == kept_safe.size
        assert np.all(kept_safe >= kept)
        assert kept_safe.sum() > kept.sum()


class TestMonteCarlo:
    """The claimed cost of a plan agrees with seeded Monte Carlo missions that follow it.

    The missions (:func:`pacexec._planning.plans.reference.simulate_plan`) draw w from the root
    belief and z from the vision model, keep the true posterior and classify by it, follow the bin z
    falls in at an expanded unknown outcome (clamped to the plan's interval) and go to x* to
    measure exactly at an open leaf; the classification's outcome is paid (the robot acts on
    it, as the model page's costs do).

    The property is stated for K >= 4 bins: with fewer, evaluating each bin at its conditional
    mean errs by several percent (measured: up to 7 % at K = 2, 3.4 % at K = 3, below 0.8 %
    from K = 4 on, over random scenarios).
    """

    @pytest.mark.parametrize("p", [0.1, 0.25, 0.4, 0.8])
    def test_refined_plans_cost_what_they_claim_within_one_percent(self, p: float) -> None:
        w = World(p_passable=p)
        forest = PlanForest(w, 0.0, w.prior)
        for _ in range(3):
            forest.expand()
        for c in (int(np.argmin(forest.c_temp)), 5, forest.n_candidates - 1):
            plan = forest.plan(c)
            costs = simulate_plan(w, plan, np.random.default_rng(c), 100_000)
            assert float(costs.mean()) == pytest.approx(plan.cost, rel=0.01)

    @settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(
        world=worlds(), plan_settings=planner_settings(min_bins=4), seed=st.integers(0, 2**32 - 1)
    )
    def test_any_scenarios_best_plan_costs_what_it_claims_within_one_percent(
        self, world: World, plan_settings: PlannerSettings, seed: int
    ) -> None:
        forest = PlanForest(world, world.x0, world.prior, settings=plan_settings)
        for _ in range(2):
            forest.expand()
        plan = forest.plan(int(np.argmin(forest.c_temp)))
        costs = simulate_plan(world, plan, np.random.default_rng(seed), 60_000)
        assert float(costs.mean()) == pytest.approx(plan.cost, rel=0.01)

    def test_the_true_width_deciding_at_the_gate_only_adds_cost(self) -> None:
        w = World(p_passable=0.4, detour_now=False)  # with it, FP* takes the hallway at once
        forest = PlanForest(w, 0.0, w.prior)
        forest.expand()
        plan = forest.plan(int(np.argmin(forest.c_temp)))
        acting = simulate_plan(w, plan, np.random.default_rng(3), 50_000)
        truth = simulate_plan(w, plan, np.random.default_rng(3), 50_000, truth_at_gate=True)
        assert np.all(truth >= acting - 1e-9)
        assert 0.0 < float(truth.mean() - acting.mean()) < 0.01 * plan.cost


class TestPlanTree:
    def test_a_plan_walks_from_the_root_to_x_star_through_its_bins(self) -> None:
        w = World(p_passable=0.4)
        forest = PlanForest(w, 0.0, w.prior, settings=PlannerSettings(n_grid=11, n_bins=4))
        forest.expand()
        forest.expand()
        plan = forest.plan(4)
        assert plan.origin == 0.0
        assert isinstance(plan.root, PlanObservation)
        assert plan.root.x == 4.0
        assert plan.root.belief == w.prior

        def leaves(node: PlanObservation | PlanHallway, depth: int) -> list[int]:
            if isinstance(node, PlanHallway):  # no look: the hallway from where it stands
                return [depth]
            if node.unknown is None:
                assert node.x == w.x_star
                return [depth]
            if node.unknown.bins is None:
                return [depth]
            assert len(node.unknown.bins) == 4
            out: list[int] = []
            for b in node.unknown.bins:
                assert b.next.x >= node.x  # a look again in place is allowed
                out += leaves(b.next, depth + 1)
            return out

        depths = leaves(plan.root, 0)
        assert max(depths) <= 2
        assert math.isclose(plan.cost, float(forest.c_temp[4]))

    def test_a_bad_candidate_index_is_refused(self) -> None:
        w = World()
        with pytest.raises(IndexError, match="candidate must lie in"):
            PlanForest(w, 0.0, w.prior).plan(99)

    def test_a_forest_without_archive_cannot_export(self) -> None:
        w = World()
        with pytest.raises(RuntimeError, match="archive"):
            PlanForest(w, 0.0, w.prior, archive=False).plan(0)

    @pytest.mark.parametrize(
        ("origin", "belief", "message"),
        [
            (-1.0, Belief(0.7, 0.2), "origin must lie on"),
            (0.0, Belief(0.7, 0.0), "positive sigma"),
            (0.0, Belief(math.nan, 0.2), "finite mu"),
        ],
    )
    def test_bad_roots_are_refused(self, origin: float, belief: Belief, message: str) -> None:
        with pytest.raises(ValueError, match=message):
            PlanForest(World(), origin, belief)
