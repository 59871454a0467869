"""Specification of the gate world (model page, section 1)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

from pacexec._model import (
    World,
    detour_cost,
    feasible_cost,
    improvement_upper_bound,
    outcomes,
    pass_cost,
    posterior,
    prob_passable,
    vision_sigma,
)


class TestWorld:
    def test_defaults_are_the_model_pages(self) -> None:
        w = World()
        assert (w.x0, w.x_star, w.x_gate, w.l_after, w.l_detour) == (0.0, 10.0, 10.5, 5.0, 30.0)
        assert (w.v_max, w.t_obs, w.robot_width, w.sigma0) == (0.5, 2.0, 0.7, 0.2)
        assert (w.vision_a, w.vision_n, w.k) == (0.01, 2.0, 2.0)

    def test_p_passable_sets_the_prior_mean_through_the_normal_quantile(self) -> None:
        w = World(p_passable=0.25)
        assert prob_passable(w, w.prior.mu, w.prior.sigma) == pytest.approx(0.25, rel=1e-12)

    def test_mu0_is_taken_as_given(self) -> None:
        assert World(mu0=0.9).prior.mu == 0.9

    def test_mu0_and_p_passable_together_are_refused(self) -> None:
        with pytest.raises(ValidationError, match="mu0 or p_passable"):
            World(mu0=0.9, p_passable=0.5)

    @pytest.mark.parametrize(
        ("fields", "message"),
        [
            ({"x0": 11.0}, "x0 must lie before x_star"),
            ({"x_gate": 9.0}, "x_star must not lie beyond x_gate"),
            ({"v_max": 0.0}, "greater than 0"),
            ({"p_passable": 1.0}, "less than 1"),
            ({"n_grid": 21}, "n_grid is a planner setting now: give it as planner.n_grid"),
            ({"n_bins": 8}, "n_bins is a planner setting now: give it as planner.n_bins"),
            ({"tau": 0.05}, "tau is a planner setting now: give it as planner.tau in a scenario"),
            ({"speed": 1.0}, "Extra inputs are not permitted"),
            ({"vision_a": 0.0}, "greater than 0"),
            ({"vision_a": 1e-200}, "vision noise s\\(x\\) = vision_a"),
            ({"vision_n": 1000.0}, "vision noise s\\(x\\) = vision_a"),
        ],
    )
    def test_inconsistent_or_unknown_fields_are_refused(
        self, fields: dict[str, float], message: str
    ) -> None:
        with pytest.raises(ValidationError, match=message):
            World.model_validate(fields)

    def test_the_world_holds_no_grid(self) -> None:
        """The candidate grid is the planner's (PlannerSettings.grid, tests/planning)."""
        assert not hasattr(World(), "grid")


class TestVision:
    def test_noise_follows_the_power_law_and_vanishes_at_x_star(self) -> None:
        w = World()
        assert vision_sigma(w, [0.0, 5.0, 10.0, 10.4]).tolist() == [1.0, 0.25, 0.0, 0.0]

    def test_exact_measurement_sets_the_posterior_to_it(self) -> None:
        mu1, s1 = posterior(0.6, 0.2, 0.75, 0.0)
        assert (float(mu1), float(s1)) == (0.75, 0.0)

    def test_posterior_is_the_precision_weighted_mean(self) -> None:
        mu1, s1 = posterior(0.6, 0.2, 0.9, 0.1)
        var1 = 1.0 / (1.0 / 0.04 + 1.0 / 0.01)
        assert float(s1) == pytest.approx(math.sqrt(var1), rel=1e-14)
        assert float(mu1) == pytest.approx(var1 * (0.6 / 0.04 + 0.9 / 0.01), rel=1e-14)


class TestOutcomes:
    @settings(max_examples=40, deadline=None)
    @given(
        mu=st.floats(0.2, 1.2),
        sigma=st.floats(0.01, 0.5),
        x=st.floats(0.0, 10.0),
    )
    def test_probabilities_sum_to_one(self, mu: float, sigma: float, x: float) -> None:
        o = outcomes(World(), mu, sigma, x)
        assert float(o.p_pass + o.p_imp + o.p_unknown) == pytest.approx(1.0, abs=1e-12)
        assert float(o.z_lo) <= float(o.z_hi)

    def test_closed_form_matches_classifying_sampled_measurements(self) -> None:
        w = World()
        mu, sigma, x = 0.65, 0.2, 7.0
        o = outcomes(w, mu, sigma, x)
        rng = np.random.default_rng(20261212)
        width = rng.normal(mu, sigma, 400_000)
        s = float(vision_sigma(w, x))
        z = width + rng.normal(0.0, s, width.size)
        mu1, s1 = posterior(mu, sigma, z, s)
        passable = mu1 - w.k * s1 > w.robot_width
        impassable = mu1 + w.k * s1 < w.robot_width
        assert passable.mean() == pytest.approx(float(o.p_pass), abs=3e-3)
        assert impassable.mean() == pytest.approx(float(o.p_imp), abs=3e-3)
        unknown = ~(passable | impassable)
        assert bool(np.all((z[unknown] >= o.z_lo) & (z[unknown] <= o.z_hi)))

    def test_observing_at_x_star_is_never_unknown(self) -> None:
        o = outcomes(World(), 0.7, 0.2, 10.0)
        assert float(o.p_unknown) == 0.0
        assert float(o.p_pass) == pytest.approx(0.5)


class TestCosts:
    def test_pass_and_detour_are_distances_over_speed(self) -> None:
        w = World()
        assert float(pass_cost(w, 10.0)) == pytest.approx((0.5 + 5.0) / 0.5)
        assert float(detour_cost(w, 10.0)) == pytest.approx((10.0 + 30.0) / 0.5)

    def test_feasible_plan_moves_to_x_star_observes_and_acts(self) -> None:
        w = World()
        expected = 10.0 / 0.5 + 2.0 + 0.3 * 11.0 + 0.7 * 80.0
        assert float(feasible_cost(w, 0.0, 0.3)) == pytest.approx(expected)

    def test_improvement_bound_is_nonnegative_and_zero_at_x_star(self) -> None:
        w = World()
        bounds = improvement_upper_bound(w, np.linspace(w.x0, w.x_star, 21), 0.4)
        assert bool(np.all(bounds >= 0.0))
        assert float(bounds[-1]) == pytest.approx(w.t_obs)


class TestTheCorridorsCandidates:
    """Which grid points a robot would pass on its way (the sliced refinement's order)."""

    def unpassed_after(self, heading: float | None, drive: float) -> list[float]:
        space = World().candidate_space(21)  # the grid 0, 0.5, ..., 10 m
        every = np.arange(space.tables.n, dtype=np.intp)
        kept = space.unpassed_after(3.0, every, heading, drive)
        return [float(x) for x in space.tables.points[kept]][:4]

    def test_a_robot_heading_on_passes_what_it_drives_over(self) -> None:
        assert self.unpassed_after(10.0, 1.2) == [4.5, 5.0, 5.5, 6.0]
        assert self.unpassed_after(10.0, 1.5) == [4.5, 5.0, 5.5, 6.0]  # 4.5 m is reached

    def test_a_robot_stops_at_its_heading(self) -> None:
        assert self.unpassed_after(3.5, 1.2) == [3.5, 4.0, 4.5, 5.0]

    def test_a_robot_standing_or_heading_back_passes_nothing_more(self) -> None:
        assert self.unpassed_after(None, 1.2) == [3.0, 3.5, 4.0, 4.5]
        assert self.unpassed_after(1.0, 1.2) == [3.0, 3.5, 4.0, 4.5]
