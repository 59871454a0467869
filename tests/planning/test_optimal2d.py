"""The 2-D optimal reference (model page, section 8): one gate exactly, checked three ways.

Its missions average to its value (Monte Carlo), the 1-D corridor drawn in 2-D gives the 1-D
optimum, and it lies between the clairvoyant bound and the plans that do not think. Small
lattices and coarse grids keep the tests fast; ``benchmarks/optimal2d.py`` runs the full ones.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from pacexec import World, clairvoyant_bound, optimal_plan, optimal_plan2d
from pacexec._model.map2d import Map2D, load_map2d
from pacexec._model.world import Belief
from pacexec._planning.optimal import Resolution
from pacexec._planning.optimal2d import (
    DEFAULT_RESOLUTION,
    HALLWAY,
    MAX_ENUMERATED_GATES,
    OptimalResult2D,
    check_solvable,
    estimate_cost,
    root_belief,
    simulate_missions2d,
)

MAPS = Path(__file__).resolve().parents[2] / "scenarios" / "maps"
#: A coarse programme for the office tests (the default is for the benchmark).
COARSE = Resolution(n_u=33, n_precision=25, n_quad=12, max_looks=4)
#: The corridor's: the 1-D default's u and quadrature, fewer precision nodes than the default.
CORRIDOR = Resolution(n_u=97, n_precision=41, n_quad=24, max_looks=4)


def read(name: str) -> dict[str, Any]:
    section: dict[str, Any] = yaml.safe_load((MAPS / f"{name}.yaml").read_text("utf-8"))["world2d"]
    return section


@pytest.fixture(scope="module")
def office() -> Map2D:
    """The office on a 1 m lattice: 36 looks."""
    return load_map2d(read("office"), spacing=1.0)


@pytest.fixture(scope="module")
def corridor() -> Map2D:
    """The 1-D corridor drawn in 2-D at the default lattice: the 21 points of the 1-D grid."""
    return load_map2d(read("corridor2d"))


@pytest.fixture(scope="module")
def office_plans(office: Map2D) -> dict[bool, OptimalResult2D]:
    """p = 0.6, where looking pays with and without the hallway now, by ``detour_now``."""
    return {
        now: optimal_plan2d(
            office, p_passable=0.6, detour_now=now, resolution=COARSE, forced_look=False
        )
        for now in (True, False)
    }


class TestOneGateOptimum:
    def test_it_lies_between_knowing_the_width_and_the_plans_that_do_not_think(
        self, office_plans: dict[bool, OptimalResult2D]
    ) -> None:
        for result in office_plans.values():
            assert result.perfect_information_cost < result.optimal_cost
            assert result.optimal_cost < result.feasible_cost
        assert office_plans[True].optimal_cost < office_plans[True].hallway_cost

    def test_the_hallway_now_never_costs_more_and_here_saves_time(
        self, office_plans: dict[bool, OptimalResult2D]
    ) -> None:
        now, forced = office_plans[True], office_plans[False]

        assert now.optimal_cost < forced.optimal_cost
        assert forced.forced_look_cost == forced.optimal_cost == forced.looking_cost
        assert not now.hallway_first
        assert now.optimal_cost == now.looking_cost

    def test_the_first_action_is_the_cheapest_root_option(
        self, office_plans: dict[bool, OptimalResult2D]
    ) -> None:
        for result in office_plans.values():
            policy = result.policy
            costs = policy.root_costs()

            assert policy.first_action() == result.first_look == int(np.argmin(costs))
            assert result.looking_cost == pytest.approx(float(costs.min()), rel=1e-15)
            assert result.first_point == tuple(policy.problem.points[result.first_look])

    def test_the_hallway_at_once_is_the_first_action_when_the_gate_is_unlikely(
        self, office: Map2D
    ) -> None:
        result = optimal_plan2d(office, p_passable=0.1, resolution=COARSE, forced_look=True)

        assert result.hallway_first
        assert result.policy.first_action() == HALLWAY
        assert result.optimal_cost == result.hallway_cost < result.looking_cost
        # Forced to look, the robot may not leave after an unknown outcome either.
        assert result.forced_look_cost is not None
        assert result.forced_look_cost > result.looking_cost

    def test_costs_may_count_from_any_point_and_the_result_reads_as_json(
        self, office_plans: dict[bool, OptimalResult2D]
    ) -> None:
        result = office_plans[True]
        policy = result.policy
        ahead = policy.problem.points[result.first_look]
        data = json.loads(result.to_json())

        # From the first look's point the robot is spared the drive there.
        assert policy.root_value(ahead) < result.optimal_cost
        assert policy.root_value(ahead) <= policy.hallway_cost(ahead)
        assert data["optimal_cost"] == result.optimal_cost
        assert data["first_point"] == list(result.first_point)
        assert "policy" not in data

    def test_a_map_of_several_gates_is_refused_with_the_bound_named(self) -> None:
        two = load_map2d(read("two_gates"), spacing=1.0)

        with pytest.raises(ValueError, match=r"one gate; this map has 2 \(south, north\)"):
            optimal_plan2d(two)

    def test_a_programme_too_large_is_refused_before_it_runs_naming_its_fields(self) -> None:
        with pytest.raises(ValueError, match=r"n_precision x n_u x looks x \(looks \+ n_quad\)"):
            check_solvable(5000, DEFAULT_RESOLUTION)
        check_solvable(300, DEFAULT_RESOLUTION)


class TestMonteCarlo:
    def test_missions_of_the_forced_look_policy_average_to_its_value_within_0_2_percent(
        self, office_plans: dict[bool, OptimalResult2D]
    ) -> None:
        result = office_plans[False]
        estimate = estimate_cost(result.policy, np.random.default_rng(7), 60_000)

        assert estimate.value == result.optimal_cost
        assert estimate.relative_half_width < 0.0015
        assert abs(estimate.relative_error) < 0.002

    def test_missions_with_the_hallway_now_average_to_its_value_within_their_noise(
        self, office_plans: dict[bool, OptimalResult2D]
    ) -> None:
        result = office_plans[True]
        estimate = estimate_cost(result.policy, np.random.default_rng(8), 20_000)
        missions = simulate_missions2d(result.policy, np.random.default_rng(9), 2_000)

        # Three standard errors (the 95 % half-width is 1.96 of them).
        assert abs(estimate.mean - estimate.value) < 3.0 / 1.96 * estimate.half_width
        assert estimate.relative_half_width < 0.003
        # Some missions leave by the hallway after an unknown outcome, none at once.
        assert 0 < missions.hallway.sum() < 2_000

    def test_the_same_generator_seed_gives_the_same_missions(
        self, office_plans: dict[bool, OptimalResult2D]
    ) -> None:
        policy = office_plans[True].policy
        first = simulate_missions2d(policy, np.random.default_rng(3), 500)
        again = simulate_missions2d(policy, np.random.default_rng(3), 500)

        np.testing.assert_array_equal(first.costs, again.costs)
        np.testing.assert_array_equal(first.looks, again.looks)
        assert first.looks.min() >= 1

    def test_a_gate_found_too_narrow_at_its_entry_costs_the_hallway_from_there(
        self, office_plans: dict[bool, OptimalResult2D]
    ) -> None:
        policy = office_plans[False].policy
        model = simulate_missions2d(policy, np.random.default_rng(5), 4000)
        truth = simulate_missions2d(policy, np.random.default_rng(5), 4000, true_outcomes=True)
        differ = truth.costs != model.costs

        np.testing.assert_array_equal(model.widths, truth.widths)
        assert differ.any()
        # Only missions that believed "passable" of a gate no wider than the robot differ,
        # and each pays more: the way back from the entry.
        assert np.all(truth.widths[differ] <= policy.problem.robot_width)
        assert np.all(truth.costs[differ] > model.costs[differ])


class TestCorridorDrawnIn2D:
    """Section 8's last paragraph: the 2-D optimum on corridor2d is the 1-D optimum."""

    @pytest.mark.parametrize(
        ("p", "detour_now"), [(0.6, True), (0.8, True), (0.25, False), (0.8, False)]
    )
    def test_the_2_d_optimum_is_the_1_d_optimum(
        self, corridor: Map2D, p: float, detour_now: bool
    ) -> None:
        world = World(p_passable=p, detour_now=detour_now)
        one = optimal_plan(world, estimate_error=False, forced_look=False)
        two = optimal_plan2d(
            corridor, p_passable=p, detour_now=detour_now, resolution=CORRIDOR, forced_look=False
        )

        assert two.belief.mu == pytest.approx(world.prior.mu, rel=1e-15)
        # Both are discretised: the 1-D reference moves by 1e-5-2e-5 at twice its resolution,
        # and the two agree to within 7e-6 here.
        assert two.optimal_cost == pytest.approx(one.optimal_cost, rel=2e-5)
        assert two.first_point == (one.first_observation, 0.0)
        assert two.hallway_first == one.hallway_first
        assert two.hallway_cost == pytest.approx(one.hallway_cost, rel=1e-9)
        assert two.feasible_cost == pytest.approx(one.feasible_cost, rel=1e-9)


class TestClairvoyantBound:
    def test_with_one_gate_it_is_knowing_the_width_for_free(
        self, office: Map2D, office_plans: dict[bool, OptimalResult2D]
    ) -> None:
        result = office_plans[True]
        bound = clairvoyant_bound(office, beliefs=[result.belief])

        assert bound == pytest.approx(result.perfect_information_cost, rel=1e-12)
        assert bound < result.optimal_cost

    def test_with_two_gates_it_weighs_the_four_patterns_as_sampled_widths_do(self) -> None:
        two = load_map2d(read("two_gates"), spacing=1.0)
        bound = clairvoyant_bound(two)
        rng = np.random.default_rng(11)
        n = 20_000
        width = two.spec.robot_width
        passable = np.stack([rng.normal(g.mu0, g.sigma0, n) > width for g in two.gates], axis=1)
        routes = {
            pattern: float(two.route_cost(two.start, [j for j, p in enumerate(pattern) if p])[0])
            for pattern in {tuple(bool(v) for v in row) for row in passable}
        }
        costs = np.array([routes[tuple(bool(v) for v in row)] for row in passable])
        half_width = 4.0 * costs.std(ddof=1) / math.sqrt(n)

        assert len(routes) == 4
        assert abs(costs.mean() - bound) < half_width
        assert bound < float(two.detour_cost(two.start)[0])

    def test_more_gates_than_it_enumerates_are_refused(self, office: Map2D) -> None:
        assert MAX_ENUMERATED_GATES == 3
        with pytest.raises(ValueError, match="one belief per gate"):
            clairvoyant_bound(office, beliefs=[Belief(0.7, 0.2), Belief(0.7, 0.2)])


class TestRootBelief:
    def test_p_passable_gives_the_prior_of_that_probability_and_the_gates_sigma(
        self, office: Map2D
    ) -> None:
        belief = root_belief(office, p_passable=0.5)

        assert belief.mu == pytest.approx(office.spec.robot_width, rel=1e-15)
        assert belief.sigma == office.prior(0)[1]
        with pytest.raises(ValueError, match="belief or p_passable"):
            optimal_plan2d(office, belief=belief, p_passable=0.5)
