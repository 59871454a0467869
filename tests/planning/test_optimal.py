"""Specification of the optimal reference (model page, section 6: a reference for the limit)."""

from __future__ import annotations

import functools
import json
import math
from typing import ClassVar

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray
from scipy.special import ndtr

from pacexec._edges.optimal_summary import optimal_summary
from pacexec._model.world import (
    Belief,
    World,
    detour_cost,
    feasible_cost,
    pass_cost,
    posterior,
    prob_passable,
    vision_sigma,
)
from pacexec._planning.optimal import (
    HALLWAY,
    OptimalPolicy,
    OptimalResult,
    Resolution,
    optimal_plan,
    solve_optimal,
)
from pacexec._planning.optimal.simulation import simulate_missions, simulate_policy
from pacexec._planning.settings import PlannerSettings

FloatArray = NDArray[np.float64]

#: The default worlds of the benchmark, and their costs at 4x the default resolution
#: (``benchmarks/optimal_convergence.py``), which agree with 2x to about 1e-5.
REFERENCE_COSTS = {0.1: 82.70143, 0.25: 78.41821, 0.4: 70.59506, 0.8: 46.07287}
REFERENCE_FIRST_OBSERVATIONS = {0.1: 3.5, 0.25: 6.0, 0.4: 7.0, 0.8: 8.5}
#: The same with every look after the first strictly ahead (``reobserve=False``): the
#: reference before looks in place were allowed, at 4x.
STRICTLY_AHEAD_COSTS = {0.1: 83.47888, 0.25: 78.71706, 0.4: 70.74227, 0.8: 46.08568}
STRICTLY_AHEAD_FIRST_OBSERVATIONS = {0.1: 4.0, 0.25: 6.5, 0.4: 7.0, 0.8: 8.5}

#: The forced-look optimum at the default resolution (``estimate_error=False``), its first
#: observation, and the mean of 2,000 missions of its policy with ``default_rng(5)``, recorded
#: at commit 4ca6938, before the hallway action existed: ``detour_now=False`` must give them
#: bit for bit on the machine that recorded them. Another CPU's BLAS kernels (OpenBLAS picks
#: them at run time) round the same sums differently in the last bits: an AMD EPYC without
#: AVX-512 gives 82.70328784870537 for 82.70328784870534 (3e-16 relative). So the costs are
#: compared to ``RECORDED``, a hundred times that and far below any change of the method.
RECORDED = 1e-13
FORCED_LOOK_BEFORE = {
    0.1: (82.70328784870534, 3.5, 82.995),
    0.4: (70.59430605582246, 7.0, 70.434),
    0.6: (58.689921330429826, 8.0, 57.5835),
    0.8: (46.07287142258638, 8.5, 45.48),
}

#: The planner's default candidate grid (21 points), on which the reference costs hold.
GRID = PlannerSettings()


def make_world(**fields: float | bool) -> World:
    """A validated world; ``World.model_validate`` keeps mypy happy without the pydantic plugin.

    ``detour_now`` defaults to False here (World's default is True): the recorded costs above
    are the paper's forced look, which the switch must leave bit for bit as they were; the
    tests of the hallway action (:class:`TestTheHallwayWithoutLooking`) turn it on.
    """
    return World.model_validate({"detour_now": False, **fields})


@functools.cache
def planned(world: World, *, estimate_error: bool = True, reobserve: bool = True) -> OptimalResult:
    """``optimal_plan(world, ...)`` on the default grid, solved once a test process: many
    tests read the same default worlds' results (frozen, so sharing them is safe)."""
    return optimal_plan(world, estimate_error=estimate_error, reobserve=reobserve)


@functools.cache
def solved(world: World, *, reobserve: bool = True) -> OptimalPolicy:
    """``solve_optimal(world, ...)`` on the default grid, solved once a test process (the
    policy is read, never changed, by the tests)."""
    return solve_optimal(world, reobserve=reobserve)


def grid_of(n_grid: int) -> PlannerSettings:
    """Planner settings with an ``n_grid``-point candidate grid (the DP's only use of them)."""
    return PlannerSettings(n_grid=n_grid)


def oracle_cost(
    world: World,
    planner: PlannerSettings,
    *,
    n_panels: int = 8,
    n_points: int = 8,
    max_looks: int | None = None,
    hallway: bool = False,
) -> float:
    """The optimal cost by plain recursion over every observation sequence.

    The slow oracle: it tracks each posterior exactly (no precision or mean grid, no
    interpolation), derives the classification thresholds itself and integrates over the
    measurement z with composite Gauss-Legendre on [z_lo, z_hi] (cut at 12 predictive standard
    deviations). With ``max_looks`` None every later look is strictly ahead; otherwise a look
    in place is allowed while the precision stays within the reach of ``Resolution.max_looks``
    (prior precision + max_looks * the sum of 1/s^2 up to the point). Its work grows as
    (n_panels * n_points) ** (looks in a sequence), so keep ``n_grid`` at 4 or 5 strictly
    ahead and at 3 with ``max_looks=2``. With ``hallway`` every decision (the root and each
    unknown state) may also take the hallway from where the robot stands, at detour(x).
    """
    grid = planner.grid(world)
    noise = vision_sigma(world, grid)
    width, k, v = world.robot_width, world.k, world.v_max
    x_node, w_node = np.polynomial.legendre.leggauss(n_points)
    inverse = np.zeros(grid.size)
    inverse[noise > 0.0] = noise[noise > 0.0] ** -2.0
    reach = world.sigma0**-2 + (max_looks or 0) * np.cumsum(inverse)

    def act(origin: float, target: int, sigma: float, mu: FloatArray) -> FloatArray:
        x, s = float(grid[target]), float(noise[target])
        base = (x - origin) / v + world.t_obs
        go = (world.x_gate - x + world.l_after) / v
        back = (x - world.x0 + world.l_detour) / v
        if s == 0.0:
            p = ndtr((mu - width) / sigma)
            result: FloatArray = base + p * go + (1.0 - p) * back
            return result
        s1 = (1.0 / sigma**2 + 1.0 / s**2) ** -0.5
        sd = math.hypot(sigma, s)
        z_hi = s**2 * ((width + k * s1) / s1**2 - mu / sigma**2)
        z_lo = s**2 * ((width - k * s1) / s1**2 - mu / sigma**2)
        cost = base + ndtr((mu - z_hi) / sd) * go + ndtr((z_lo - mu) / sd) * back
        lo = np.maximum(z_lo, mu - 12.0 * sd)
        hi = np.minimum(z_hi, mu + 12.0 * sd)
        panel = np.maximum(hi - lo, 0.0) / n_panels
        starts = lo[:, None] + panel[:, None] * np.arange(n_panels)
        z = (starts[:, :, None] + panel[:, None, None] * (x_node + 1.0) / 2.0).reshape(mu.size, -1)
        weight = np.repeat(panel, n_panels * n_points).reshape(z.shape) * np.tile(
            w_node / 2, n_panels
        )
        density = np.exp(-0.5 * ((z - mu[:, None]) / sd) ** 2) / (sd * math.sqrt(2.0 * math.pi))
        mu1 = s1**2 * (mu[:, None] / sigma**2 + z / s**2)
        later = value(target, s1, mu1.ravel()).reshape(z.shape)
        total: FloatArray = cost + (weight * density * later).sum(axis=1)
        return total

    def value(index: int, sigma: float, mu: FloatArray) -> FloatArray:
        again = max_looks is not None and sigma**-2 + inverse[index] <= reach[index] * (1 + 1e-9)
        first = index if again else index + 1
        options = [act(float(grid[index]), t, sigma, mu) for t in range(first, grid.size)]
        if hallway:
            back = (float(grid[index]) - world.x0 + world.l_detour) / v
            options.append(np.full(mu.shape, back))
        best: FloatArray = np.min(options, axis=0)
        return best

    root = np.array([world.prior_mean])
    looks = min(act(world.x0, t, world.sigma0, root)[0] for t in range(grid.size))
    return float(min(looks, world.l_detour / v)) if hallway else float(looks)


def no_information_costs(world: World) -> tuple[float, float]:
    """(pass, detour) after one observation at x0: what an (almost) certain gate costs."""
    return (
        world.t_obs + float(pass_cost(world, world.x0)),
        world.t_obs + float(detour_cost(world, world.x0)),
    )


class TestOptimalPlan:
    @pytest.mark.parametrize("p", sorted(REFERENCE_COSTS))
    def test_the_default_worlds_cost_what_the_converged_solve_says(self, p: float) -> None:
        result = planned(make_world(p_passable=p))
        assert result.optimal_cost == pytest.approx(REFERENCE_COSTS[p], rel=1e-4)
        assert result.first_observation == REFERENCE_FIRST_OBSERVATIONS[p]

    @pytest.mark.parametrize("p", [0.01, 0.1, 0.25, 0.4, 0.6, 0.8, 0.99])
    def test_the_cost_lies_between_perfect_information_and_the_feasible_plan(
        self, p: float
    ) -> None:
        world = make_world(p_passable=p)
        result = planned(world, estimate_error=False)
        informed = p * pass_cost(world, world.x0) + (1 - p) * detour_cost(world, world.x0)
        assert result.perfect_information_cost == pytest.approx(float(informed))
        assert result.feasible_cost == pytest.approx(float(feasible_cost(world, world.x0, p)))
        assert result.perfect_information_cost < result.optimal_cost <= result.feasible_cost

    def test_observing_first_at_x_star_is_the_feasible_plan(self) -> None:
        result = planned(make_world(p_passable=0.4), estimate_error=False)
        assert result.candidates[-1] == 10.0
        assert result.candidate_costs[-1] == pytest.approx(result.feasible_cost, rel=1e-12)

    def test_the_first_observation_is_the_cheapest_candidate_on_the_grid(self) -> None:
        world = make_world(p_passable=0.25)
        result = planned(world, estimate_error=False)
        assert result.candidates == tuple(GRID.grid(world))
        assert result.optimal_cost == min(result.candidate_costs)
        assert result.candidates[result.first_index] == result.first_observation

    def test_a_nearly_certain_passable_gate_costs_one_look_and_the_pass(self) -> None:
        world = make_world(p_passable=0.9999)
        assert optimal_plan(world).optimal_cost == pytest.approx(
            no_information_costs(world)[0], rel=1e-3
        )

    def test_a_nearly_certain_impassable_gate_costs_one_look_and_the_detour(self) -> None:
        world = make_world(p_passable=0.0001)
        result = optimal_plan(world)
        assert result.optimal_cost == pytest.approx(no_information_costs(world)[1], rel=1e-3)
        assert result.first_observation == world.x0

    @pytest.mark.slow
    def test_the_cost_rises_from_the_sure_detour_to_one_peak_then_falls_to_the_sure_pass(
        self,
    ) -> None:
        ps = (0.0001, 0.01, 0.05, 0.1, 0.2, 0.4, 0.6, 0.8, 0.95, 0.9999)
        costs = [planned(make_world(p_passable=p), estimate_error=False).optimal_cost for p in ps]
        peak = int(np.argmax(costs))
        assert 0 < peak < len(ps) - 1
        assert costs[: peak + 1] == sorted(costs[: peak + 1])
        assert costs[peak:] == sorted(costs[peak:], reverse=True)

    def test_the_first_observation_moves_towards_x_star_as_p_passable_grows(self) -> None:
        firsts = [REFERENCE_FIRST_OBSERVATIONS[p] for p in sorted(REFERENCE_FIRST_OBSERVATIONS)]
        assert firsts == sorted(firsts)

    def test_a_near_exact_camera_observes_at_once_where_the_robot_stands(self) -> None:
        # (An exact camera, vision_a = 0, is refused by World: only x* measures exactly.)
        world = make_world(p_passable=0.4, vision_a=1e-8)
        result = planned(world, estimate_error=False)
        assert result.first_observation == world.x0
        assert result.optimal_cost == pytest.approx(
            world.t_obs + result.perfect_information_cost, rel=1e-5
        )

    def test_a_robot_between_grid_points_pays_the_travel_to_the_next_one(self) -> None:
        world = make_world(p_passable=0.4)
        on_grid = optimal_plan(world, position=5.0, estimate_error=False)
        between = optimal_plan(world, position=4.8, estimate_error=False)
        assert between.candidates == on_grid.candidates
        assert between.optimal_cost == pytest.approx(
            on_grid.optimal_cost + 0.2 / world.v_max, rel=1e-12
        )

    def test_replanning_from_a_posterior_agrees_with_the_policy_value(self) -> None:
        world = make_world(p_passable=0.4)
        policy = solved(world)
        index = 12
        x = float(policy.grid[index])
        mu, sigma = posterior(world.prior.mu, world.sigma0, 0.72, vision_sigma(world, x))
        replanned = optimal_plan(
            world, belief=Belief(float(mu), float(sigma)), position=x, estimate_error=False
        )
        # A new episode faces the same choices, looking again where it stands included.
        assert replanned.candidates[0] == x
        assert replanned.optimal_cost == pytest.approx(
            float(policy.value(index, mu, sigma)), rel=1e-4
        )

    def test_the_summary_is_json_with_the_cost_and_the_first_observation(self) -> None:
        summary = json.loads(json.dumps(optimal_summary(make_world(p_passable=0.8))))
        assert summary["optimal_cost"] == pytest.approx(REFERENCE_COSTS[0.8], rel=1e-4)
        assert summary["first_observation"] == 8.5
        assert summary["resolution"] == Resolution().to_dict()
        assert summary["reobserve"] is True
        assert 0.0 <= summary["error_estimate"] < 1e-3

    def test_to_json_round_trips_to_to_dict(self) -> None:
        result = optimal_plan(make_world(p_passable=0.25), settings=grid_of(6))
        assert isinstance(result, OptimalResult)
        assert json.loads(result.to_json()) == result.to_dict()

    @pytest.mark.parametrize(
        ("kwargs", "message"),
        [
            ({"position": -1.0}, "position must lie on"),
            ({"position": 10.5}, "position must lie on"),
            ({"belief": Belief(0.7, 0.0)}, "positive sigma"),
        ],
    )
    def test_a_root_off_the_corridor_or_without_uncertainty_is_refused(
        self, kwargs: dict[str, object], message: str
    ) -> None:
        with pytest.raises(ValueError, match=message):
            optimal_plan(make_world(), **kwargs)  # type: ignore[arg-type]


class TestResolution:
    @pytest.mark.slow
    def test_halving_the_resolution_changes_the_default_worlds_by_under_0_1_percent(
        self,
    ) -> None:
        for p in REFERENCE_COSTS:
            error = planned(make_world(p_passable=p)).error_estimate
            assert error is not None
            assert error < 1e-3

    def test_scaling_refines_every_grid_and_the_precision_reach(self) -> None:
        default = Resolution(n_u=97, n_precision=8, n_quad=24, max_looks=4)
        assert default.scaled(2) == Resolution(193, 15, 48, 8)
        assert default.scaled(0.5) == Resolution(49, 5, 12, 2)

    @pytest.mark.parametrize(
        ("sizes", "message"), [({"n_u": 2}, "n_u >= 3"), ({"max_looks": 0}, "max_looks >= 1")]
    )
    def test_too_coarse_a_resolution_is_refused(self, sizes: dict[str, int], message: str) -> None:
        with pytest.raises(ValueError, match=message):
            Resolution(**sizes)


class TestReobserving:
    @pytest.mark.parametrize("p", sorted(STRICTLY_AHEAD_COSTS))
    def test_forbidding_looks_in_place_gives_the_strictly_ahead_reference(self, p: float) -> None:
        result = planned(make_world(p_passable=p), reobserve=False)
        assert result.optimal_cost == pytest.approx(STRICTLY_AHEAD_COSTS[p], rel=1e-4)
        assert result.first_observation == STRICTLY_AHEAD_FIRST_OBSERVATIONS[p]
        assert result.reobserve is False

    @pytest.mark.parametrize("p", sorted(REFERENCE_COSTS))
    def test_looking_in_place_lowers_every_default_worlds_cost(self, p: float) -> None:
        world = make_world(p_passable=p)
        free = planned(world, estimate_error=False).optimal_cost
        ahead = planned(world, estimate_error=False, reobserve=False).optimal_cost
        assert free < ahead - 0.01

    def test_near_the_impassable_edge_the_policy_looks_again_where_it_stands(self) -> None:
        world = make_world(p_passable=0.25)
        policy = solved(world)
        ahead = solved(world, reobserve=False)
        for index in (4, 12, 19):
            sigma = float(np.exp(-0.5 * policy._log_precision[index][0]))
            mu = world.robot_width - world.k * sigma
            assert policy.next_index(index, mu, sigma) == index
            assert policy.next_observation(index, mu, sigma) == policy.grid[index]
            assert ahead.next_index(index, mu, sigma) > index
            gain = float(ahead.value(index, mu, sigma) - policy.value(index, mu, sigma))
            assert gain > 0.5

    def test_the_policys_missions_look_in_place_and_strictly_ahead_ones_never_do(self) -> None:
        world = make_world(p_passable=0.25)
        free = simulate_missions(solved(world), np.random.default_rng(5), 4_000)
        ahead = simulate_missions(solved(world, reobserve=False), np.random.default_rng(5), 4_000)
        assert 0.1 < np.mean(free.in_place > 0) < 0.9
        assert not ahead.in_place.any()
        assert np.all(free.in_place < free.looks)
        assert free.costs.mean() < ahead.costs.mean()

    def test_no_look_in_place_is_offered_beyond_the_precision_reach(self) -> None:
        world = make_world(p_passable=0.25)
        policy = solve_optimal(world, resolution=Resolution(max_looks=1))
        index = 12
        # One look at every point up to x_12: the reach of max_looks=1.
        sigma = float(np.exp(-0.5 * policy._log_precision[index][-1]))
        mu = world.robot_width - world.k * sigma
        assert policy.next_index(index, mu, sigma) > index
        assert solved(world).next_index(index, mu, sigma) == index

    @pytest.mark.slow
    @settings(max_examples=15, deadline=None)
    @given(
        p=st.floats(0.02, 0.98),
        t_obs=st.floats(0.0, 4.0),
        vision_a=st.floats(0.001, 0.05),
        n_grid=st.integers(2, 8),
    )
    def test_allowing_looks_in_place_never_makes_the_optimum_dearer(
        self, p: float, t_obs: float, vision_a: float, n_grid: int
    ) -> None:
        world = make_world(p_passable=p, t_obs=t_obs, vision_a=vision_a)
        grid = grid_of(n_grid)
        free = optimal_plan(world, estimate_error=False, settings=grid).optimal_cost
        ahead = optimal_plan(world, estimate_error=False, reobserve=False, settings=grid)
        assert free <= ahead.optimal_cost * (1 + 1e-9)


class TestAgainstTheRecursiveOracle:
    @pytest.mark.parametrize("p", [0.1, 0.4, 0.8])
    def test_on_a_three_point_grid_looks_in_place_match_exact_recursion(self, p: float) -> None:
        world, grid = make_world(p_passable=p, vision_a=0.003, t_obs=0.5), grid_of(3)
        expected = oracle_cost(world, grid, n_panels=6, n_points=6, max_looks=2)
        result = optimal_plan(
            world, resolution=Resolution(max_looks=2), estimate_error=False, settings=grid
        )
        assert result.optimal_cost == pytest.approx(expected, rel=1e-4)
        # ... and they matter there: strictly ahead costs over 1 % more.
        assert oracle_cost(world, grid, n_panels=6, n_points=6) > 1.01 * expected

    @settings(max_examples=10, deadline=None)
    @given(
        p=st.floats(0.02, 0.98),
        t_obs=st.floats(0.2, 4.0),
        sigma0=st.floats(0.05, 0.5),
        vision_a=st.floats(0.0005, 0.02),
        k=st.floats(1.0, 3.0),
    )
    def test_on_random_three_point_worlds_looks_in_place_match_exact_recursion(
        self, p: float, t_obs: float, sigma0: float, vision_a: float, k: float
    ) -> None:
        world = make_world(p_passable=p, t_obs=t_obs, sigma0=sigma0, vision_a=vision_a, k=k)
        grid = grid_of(3)
        result = optimal_plan(
            world, resolution=Resolution(max_looks=2), estimate_error=False, settings=grid
        )
        assert result.optimal_cost == pytest.approx(
            oracle_cost(world, grid, n_panels=6, n_points=6, max_looks=2), rel=2e-4
        )

    @pytest.mark.parametrize("p", [0.1, 0.4, 0.8])
    def test_strictly_ahead_on_a_five_point_grid_the_tables_match_exact_recursion(
        self, p: float
    ) -> None:
        world, grid = make_world(p_passable=p, vision_a=0.003, t_obs=0.5), grid_of(5)
        expected = oracle_cost(world, grid, n_panels=8, n_points=6)
        result = optimal_plan(world, reobserve=False, settings=grid)
        assert result.optimal_cost == pytest.approx(expected, rel=1e-4)

    def test_interpolating_in_precision_with_two_nodes_stays_within_0_01_percent(self) -> None:
        world = make_world(p_passable=0.5, vision_a=0.05, vision_n=1.0, t_obs=0.3)
        grid, coarse = grid_of(5), Resolution(n_precision=2)
        result = optimal_plan(world, resolution=coarse, reobserve=False, settings=grid)
        assert result.optimal_cost == (
            pytest.approx(oracle_cost(world, grid, n_panels=8, n_points=6), rel=1e-4)
        )

    @settings(max_examples=15, deadline=None)
    @given(
        p=st.floats(0.02, 0.98),
        t_obs=st.floats(0.0, 4.0),
        sigma0=st.floats(0.05, 0.5),
        vision_a=st.floats(0.0005, 0.05),
        k=st.floats(1.0, 3.0),
    )
    def test_strictly_ahead_on_random_four_point_worlds_the_tables_match_exact_recursion(
        self, p: float, t_obs: float, sigma0: float, vision_a: float, k: float
    ) -> None:
        world = make_world(p_passable=p, t_obs=t_obs, sigma0=sigma0, vision_a=vision_a, k=k)
        grid = grid_of(4)
        result = optimal_plan(world, estimate_error=False, reobserve=False, settings=grid)
        assert result.optimal_cost == pytest.approx(oracle_cost(world, grid), rel=2e-4)


class TestMonteCarlo:
    #: Missions per world: enough for a 99 % half-width under 0.5 % of the cost.
    MISSIONS: ClassVar[dict[float, int]] = {0.1: 50_000, 0.25: 50_000, 0.4: 60_000, 0.8: 100_000}
    SEED = 1998

    @pytest.mark.slow
    @pytest.mark.parametrize("p", sorted(MISSIONS))
    def test_seeded_missions_following_the_policy_average_to_the_dp_cost(self, p: float) -> None:
        world = make_world(p_passable=p)
        policy = solved(world)
        expected = float(policy.root_costs()[1].min())
        rng = np.random.default_rng([self.SEED, round(1000 * p)])
        widths = rng.normal(world.prior.mu, world.sigma0, self.MISSIONS[p])
        costs = simulate_policy(policy, rng, widths.size, widths=widths)
        half_width = 2.576 * costs.std(ddof=1) / math.sqrt(costs.size)
        assert half_width < 0.005 * expected
        assert abs(costs.mean() - expected) < half_width
        # Sharper: the true passability (mean p, known) as a control variate cuts the
        # variance several-fold, which tests the DP to about 0.1 %.
        passable = (widths > world.robot_width).astype(np.float64)
        beta = np.cov(costs, passable)[0, 1] / passable.var(ddof=1)
        adjusted = costs - beta * (passable - p)
        sharp = 2.576 * adjusted.std(ddof=1) / math.sqrt(costs.size)
        assert sharp < 0.0015 * expected
        assert abs(adjusted.mean() - expected) < sharp

    def test_the_same_seed_flies_the_same_missions(self) -> None:
        policy = solve_optimal(make_world(p_passable=0.4), settings=grid_of(8))
        first = simulate_missions(policy, np.random.default_rng(7), 500)
        again = simulate_missions(policy, np.random.default_rng(7), 500)
        assert np.array_equal(first.costs, again.costs)
        assert np.array_equal(first.in_place, again.in_place)
        assert np.array_equal(simulate_policy(policy, np.random.default_rng(7), 500), first.costs)

    def test_every_mission_costs_a_pass_or_a_detour_plus_its_looks_and_travel(self) -> None:
        world = make_world(p_passable=0.4)
        flown = simulate_missions(solved(world), np.random.default_rng(3), 2_000)
        assert flown.costs.min() >= world.t_obs + float(pass_cost(world, world.x0))
        most = flown.looks * world.t_obs + float(
            detour_cost(world, world.x_star) + (world.x_star - world.x0) / world.v_max
        )
        assert np.all(flown.costs <= most + 1e-9)
        assert flown.looks.min() >= 1


class TestPolicy:
    @pytest.mark.parametrize("reobserve", [True, False])
    def test_after_an_unknown_outcome_the_next_point_is_here_or_ahead_when_allowed(
        self, reobserve: bool
    ) -> None:
        world = make_world(p_passable=0.4)
        policy = solve_optimal(world, reobserve=reobserve)
        for index in (0, 7, 14, 19):
            sigma = float(np.exp(-0.5 * policy._log_precision[index][0]))
            mu = world.robot_width + np.linspace(-world.k, world.k, 9) * sigma
            chosen = policy.next_index(index, mu, sigma)
            assert np.all(chosen >= index if reobserve else chosen > index)
            assert np.array_equal(policy.next_observation(index, mu, sigma), policy.grid[chosen])

    @pytest.mark.parametrize("reobserve", [True, False])
    def test_its_value_at_a_table_node_is_the_tables_entry(self, reobserve: bool) -> None:
        world = make_world(p_passable=0.4)
        policy = solve_optimal(world, reobserve=reobserve)
        for index in (3, 11, 18):
            precision = np.exp(policy._log_precision[index])
            u = np.linspace(-world.k, world.k, policy.resolution.n_u)
            sigma = precision[:, None] ** -0.5
            mu = world.robot_width + u * sigma
            np.testing.assert_allclose(
                policy.value(index, mu, sigma), policy._tables[index], rtol=1e-12
            )

    def test_the_policy_begins_with_the_plans_first_observation(self) -> None:
        world = make_world(p_passable=0.25)
        policy = solved(world)
        assert policy.grid[policy.first_index()] == REFERENCE_FIRST_OBSERVATIONS[0.25]

    def test_x_star_has_no_next_observation(self) -> None:
        policy = solve_optimal(make_world(), settings=grid_of(5))
        with pytest.raises(ValueError, match="x\\* is exact"):
            policy.next_index(4, 0.7, 0.01)


class TestProperties:
    worlds = st.builds(
        World,
        p_passable=st.floats(0.02, 0.98),
        t_obs=st.floats(0.0, 5.0),
        v_max=st.floats(0.2, 2.0),
        sigma0=st.floats(0.05, 0.5),
        vision_a=st.floats(0.001, 0.05),
    )
    grids = st.builds(grid_of, st.integers(2, 11))

    @pytest.mark.slow
    @settings(max_examples=25, deadline=None)
    @given(world=worlds, grid=grids)
    def test_the_cost_is_bracketed_by_perfect_information_and_the_feasible_plan(
        self, world: World, grid: PlannerSettings
    ) -> None:
        # The model pays the classification's outcome, and a "passable" classification only
        # needs P(w > W | z) > Phi(k); so a plan may be classified passable with probability up
        # to p / Phi(k) > p, and with t_obs near 0 can undercut perfect information. The sound
        # lower bound therefore gives passing that larger probability (detour >= pass here).
        result = optimal_plan(world, estimate_error=False, settings=grid)
        p = float(prob_passable(world, world.prior.mu, world.prior.sigma))
        q = min(1.0, p / float(ndtr(world.k)))
        lower = q * float(pass_cost(world, world.x0)) + (1 - q) * float(
            detour_cost(world, world.x0)
        )
        assert lower <= result.optimal_cost * (1 + 1e-12)
        assert result.optimal_cost <= result.feasible_cost * (1 + 1e-12)
        assert result.candidate_costs[-1] == pytest.approx(result.feasible_cost, rel=1e-12)

    @pytest.mark.slow
    @settings(max_examples=15, deadline=None)
    @given(world=worlds, grid=grids, extra=st.floats(0.1, 3.0))
    def test_slower_looks_never_make_the_optimum_cheaper(
        self, world: World, grid: PlannerSettings, extra: float
    ) -> None:
        slower = world.model_copy(update={"t_obs": world.t_obs + extra})
        before = optimal_plan(world, estimate_error=False, settings=grid).optimal_cost
        after = optimal_plan(slower, estimate_error=False, settings=grid).optimal_cost
        assert after >= before * (1 - 1e-6)

    @pytest.mark.slow
    @settings(max_examples=15, deadline=None)
    @given(world=worlds, grid=grids, extra=st.floats(1.0, 30.0))
    def test_a_longer_detour_never_makes_the_optimum_cheaper(
        self, world: World, grid: PlannerSettings, extra: float
    ) -> None:
        longer = world.model_copy(update={"l_detour": world.l_detour + extra})
        before = optimal_plan(world, estimate_error=False, settings=grid).optimal_cost
        after = optimal_plan(longer, estimate_error=False, settings=grid).optimal_cost
        assert after >= before * (1 - 1e-6)


class TestTheHallwayWithoutLooking:
    """docs/model.md section 10: with ``detour_now`` every decision may take the hallway."""

    @pytest.mark.parametrize("p", sorted(FORCED_LOOK_BEFORE))
    def test_without_the_switch_every_number_is_the_one_recorded_before_the_action(
        self, p: float
    ) -> None:
        world = make_world(p_passable=p)
        assert world.detour_now is False
        cost, first, mission_mean = FORCED_LOOK_BEFORE[p]
        result = planned(world, estimate_error=False)
        assert result.optimal_cost == pytest.approx(cost, rel=RECORDED, abs=0.0)
        assert result.first_observation == first
        assert result.forced_look_cost == result.looking_cost == result.optimal_cost
        assert result.detour_now is False
        assert result.hallway_first is False
        flown = simulate_missions(solved(world), np.random.default_rng(5), 2_000)
        assert float(flown.costs.mean()) == mission_mean
        assert not flown.hallway.any()

    @pytest.mark.parametrize("p", [0.3, 0.6, 0.9])
    def test_the_root_value_is_the_least_of_the_hallway_and_the_first_looks_with_the_action(
        self, p: float
    ) -> None:
        world = make_world(p_passable=p, detour_now=True)
        with_action, forced = solved(world), solved(make_world(p_passable=p))
        hallway = float(detour_cost(world, world.x0))
        value = with_action.root_value()
        # Later states may take the hallway too, so the value is at most both ...
        assert value <= min(hallway, forced.root_value())
        # ... and exactly the least of the hallway now and every first look with the action.
        assert value == min(hallway, float(with_action.root_costs()[1].min()))
        # Having the hallway after an unknown outcome never makes a first look dearer.
        assert np.all(with_action.root_costs()[1] <= forced.root_costs()[1] * (1 + 1e-12))

    def test_the_hallway_after_an_unknown_outcome_lowers_the_optimum_below_both(self) -> None:
        # At p 0.6 the root looks; the hallway later is worth 0.1 s over the forced look.
        result = optimal_plan(make_world(p_passable=0.6, detour_now=True), estimate_error=False)
        assert not result.hallway_first
        assert result.optimal_cost == result.looking_cost
        assert result.forced_look_cost is not None
        assert result.optimal_cost < min(result.hallway_cost, result.forced_look_cost) - 0.05
        assert result.forced_look_cost == pytest.approx(
            FORCED_LOOK_BEFORE[0.6][0], rel=RECORDED, abs=0.0
        )

    def test_at_p_0_1_the_default_world_takes_the_hallway_at_once(self) -> None:
        world = World(p_passable=0.1)
        result = optimal_plan(world)
        assert result.detour_now is True
        assert result.hallway_first is True
        assert result.optimal_cost == result.hallway_cost == 60.0
        assert result.looking_cost > 60.0
        assert result.forced_look_cost == pytest.approx(
            FORCED_LOOK_BEFORE[0.1][0], rel=RECORDED, abs=0.0
        )
        policy = solved(world)
        assert policy.first_index() == HALLWAY
        flown = simulate_missions(policy, np.random.default_rng(1), 1_000)
        assert np.all(flown.costs == 60.0)
        assert flown.hallway.all()
        assert not flown.looks.any()

    def test_at_p_0_8_the_default_world_looks_first(self) -> None:
        world = World(p_passable=0.8)
        result = optimal_plan(world)
        assert result.hallway_first is False
        assert result.optimal_cost == result.looking_cost < result.hallway_cost
        assert result.forced_look_cost is not None
        assert result.optimal_cost <= result.forced_look_cost
        assert solved(world).first_index() == result.first_index >= 0

    def test_after_an_unknown_outcome_the_policy_takes_the_hallway_near_the_impassable_edge(
        self,
    ) -> None:
        world = World(p_passable=0.6)
        policy = solved(world)
        for index in (0, 10, 19):
            sigma = float(np.exp(-0.5 * policy._log_precision[index][0]))
            mu = world.robot_width + np.linspace(-world.k, world.k, 9) * sigma
            chosen = policy.next_index(index, mu, sigma)
            hallway = chosen == HALLWAY
            # The hallway below the band's middle, a look (here or ahead) above it.
            assert hallway[0]
            assert not hallway[-1]
            assert np.all(chosen[~hallway] >= index)
            where = policy.next_observation(index, mu, sigma)
            assert np.all(np.isnan(where) == hallway)
            assert np.array_equal(where[~hallway], policy.grid[chosen[~hallway]])
            back = float(detour_cost(world, policy.grid[index]))
            assert np.all(policy.value(index, mu, sigma)[hallway] == back)
            assert np.all(policy.value(index, mu, sigma)[~hallway] <= back)

    @pytest.mark.slow
    @pytest.mark.parametrize("p", [0.6, 0.8])
    def test_seeded_missions_average_to_the_dp_value_within_0_2_percent(self, p: float) -> None:
        world = World(p_passable=p)
        policy = solved(world)
        expected = policy.root_value()
        rng = np.random.default_rng([1998, round(1000 * p), 9])
        n = 100_000
        widths = rng.normal(world.prior.mu, world.sigma0, n)
        flown = simulate_missions(policy, rng, n, widths=widths)
        # Some missions take the hallway after an unknown outcome: that path is tested too.
        assert 0.01 < flown.hallway.mean() < 0.5
        assert np.all(flown.looks[flown.hallway] >= 1)
        plain = 2.576 * flown.costs.std(ddof=1) / math.sqrt(n)
        assert abs(flown.costs.mean() - expected) < plain
        # The true passability (mean p, known) as a control variate: a standard error of
        # about 0.03 %, so 0.2 % is over six of them.
        passable = (widths > world.robot_width).astype(np.float64)
        beta = np.cov(flown.costs, passable)[0, 1] / passable.var(ddof=1)
        adjusted = flown.costs - beta * (passable - p)
        se = adjusted.std(ddof=1) / math.sqrt(n)
        assert se < 0.0005 * expected
        assert abs(adjusted.mean() - expected) < 0.002 * expected

    def test_on_a_three_point_grid_the_action_matches_exact_recursion(self) -> None:
        world = make_world(p_passable=0.4, vision_a=0.003, t_obs=0.5, detour_now=True)
        grid = grid_of(3)
        expected = oracle_cost(world, grid, n_panels=6, n_points=6, max_looks=2, hallway=True)
        result = optimal_plan(
            world, resolution=Resolution(max_looks=2), estimate_error=False, settings=grid
        )
        assert not result.hallway_first
        assert result.optimal_cost == pytest.approx(expected, rel=1e-4)
        # The hallway after unknown outcomes is worth over 5 % here (the forced look's oracle).
        assert oracle_cost(world, grid, n_panels=6, n_points=6, max_looks=2) > 1.05 * expected
        assert result.forced_look_cost is not None
        assert result.forced_look_cost > 1.05 * expected

    def test_the_summary_reports_the_hallway_the_forced_look_and_the_switch(self) -> None:
        summary = json.loads(json.dumps(optimal_summary(World())))
        assert summary["detour_now"] is True
        assert summary["hallway_first"] is True
        assert summary["optimal_cost"] == summary["hallway_cost"] == 60.0
        assert summary["forced_look_cost"] == pytest.approx(
            FORCED_LOOK_BEFORE[0.4][0], rel=RECORDED, abs=0.0
        )
        assert summary["looking_cost"] == min(summary["candidate_costs"]) > 60.0
        assert summary["candidates"][summary["first_index"]] == summary["first_observation"]
        assert summary["first_point"] == summary["first_observation"]  # a map's key too
