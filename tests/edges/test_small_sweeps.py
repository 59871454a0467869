"""Small sweeps are honest: stratified means, intervals that cover, plain words for gaps."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pacexec._edges.sweep import MeanCI, SweepPoint, format_table

GATE, DETOUR = 40.0, 75.0  # the synthetic population's stratum means [s]


def population(rng: np.random.Generator, p: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """``n`` worlds: passable with probability ``p``; gate 40 s (sd 2, skewed), detour 75 s."""
    passable = rng.random(n) < p
    gate = GATE - 2.0 + rng.gamma(4.0, 0.5, n)  # mean 40, sd 1, skewed to the right
    detour = DETOUR + rng.normal(0.0, 4.0, n)
    return np.where(passable, gate, detour), passable


def point(p: float, ratio: MeanCI, optimal: float = 50.0) -> SweepPoint:
    """A sweep point of one strategy whose stratified mean is ``ratio`` x the optimum."""
    mean = ratio.scaled(optimal)
    plain = MeanCI(mean.mean, mean.half_width, mean.n)
    return SweepPoint(p, {"oracle": plain}, {"oracle": mean}, None, optimal, 0)


class TestTheStratifiedMean:
    def test_it_weights_each_strata_mean_by_its_known_probability(self) -> None:
        values = [30.0, 32.0, 80.0, 84.0, 31.0]
        passable = [True, True, False, False, True]

        ci = MeanCI.stratified(values, passable, 0.9)

        assert ci.mean == pytest.approx(0.9 * 31.0 + 0.1 * 82.0)
        assert (ci.n, ci.strata, ci.empty_strata) == (5, (3, 2), ())
        assert 0.0 < ci.half_width < math.inf

    def test_a_stratum_without_a_world_gives_no_estimate_rather_than_a_biased_one(self) -> None:
        ci = MeanCI.stratified([40.0, 41.0, 42.0], [True, True, True], 0.9)

        assert math.isnan(ci.mean)
        assert math.isnan(ci.half_width)
        assert ci.empty_strata == ("impassable",)

    def test_one_world_in_a_stratum_leaves_the_interval_unknown(self) -> None:
        ci = MeanCI.stratified([40.0, 41.0, 80.0], [True, True, False], 0.5)

        assert ci.mean == pytest.approx(0.5 * 40.5 + 0.5 * 80.0)
        assert ci.half_width == math.inf

    def test_scaling_keeps_the_strata(self) -> None:
        ci = MeanCI.stratified([40.0, 41.0, 80.0, 82.0], [True, True, False, False], 0.5)

        assert ci.scaled(0.5).strata == (2, 2)


class TestByCoverageSimulation:
    """On a synthetic population with known mean, at small N, many times over."""

    @pytest.mark.parametrize("n", [8, 20, 50])
    @pytest.mark.parametrize("p", [0.3, 0.9])
    def test_the_interval_covers_the_true_mean_at_least_95_percent_of_the_time(
        self, n: int, p: float
    ) -> None:
        rng = np.random.default_rng(20261215 + n + int(100 * p))
        truth = p * GATE + (1 - p) * DETOUR
        estimates, covered = [], []
        for _ in range(1500):
            values, passable = population(rng, p, n)
            ci = MeanCI.stratified(values, passable, p)
            if not math.isfinite(ci.half_width):
                continue  # a stratum with fewer than two worlds: no interval is claimed
            estimates.append(ci.mean)
            covered.append(abs(ci.mean - truth) <= ci.half_width)

        assert len(covered) > 200
        assert 0.945 <= np.mean(covered) <= 1.0
        # Unbiased given the strata it could estimate: within 4 standard errors.
        assert abs(np.mean(estimates) - truth) < 4 * np.std(estimates) / math.sqrt(len(estimates))

    def test_the_plain_mean_interval_does_not_cover_at_small_n(self) -> None:
        """Why the sweep stratifies: the plain interval misses a rare stratum (p 0.9, N 20)."""
        rng = np.random.default_rng(7)
        truth = 0.9 * GATE + 0.1 * DETOUR
        covered = []
        for _ in range(1500):
            values, _passable = population(rng, 0.9, 20)
            ci = MeanCI.of(values)
            covered.append(abs(ci.mean - truth) <= ci.half_width)

        assert np.mean(covered) < 0.9


class TestTheTable:
    def test_it_says_plainly_when_a_stratum_has_no_world(self) -> None:
        ci = MeanCI.stratified([40.0, 41.0], [True, True], 0.9).scaled(1 / 50)

        table = format_table([point(0.9, ci)], ["oracle"])

        assert table.splitlines()[2].split() == ["0.9", "50.00", "n/a"]
        assert table.splitlines()[-2].split() == ["0.9", "n/a", "2/0"]
        assert table.splitlines()[-1] == (
            "p 0.9: no impassable world among the 2 sampled (each is impassable with "
            "probability 0.10): no unbiased ratio (n/a); sample more worlds"
        )

    def test_it_warns_of_a_ratio_below_1_beyond_its_interval(self) -> None:
        low = MeanCI(0.84, 0.007, 20, (18, 2))

        table = format_table([point(0.9, low)], ["oracle"])

        assert "!  0.8400 ±0.007" in table
        assert table.splitlines()[-1] == (
            "WARNING: oracle at p 0.9 is 0.8400 ± 0.007 of the optimum, below 1 beyond its 95% "
            "CI: a sampling accident (about 1 in 40 cells) or a bug"
        )

    def test_a_ratio_below_1_within_its_interval_is_no_warning(self) -> None:
        table = format_table([point(0.5, MeanCI(0.99, 0.02, 40, (20, 20)))], ["oracle"])

        assert "WARNING" not in table
        assert "!" not in table
