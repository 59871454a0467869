"""Sample means with Student-t 95 % intervals: plain, with a control variate, or stratified.

A sweep's ratio to the optimal reference uses :meth:`MeanCI.stratified`: the worlds split by
the gate's true passability, whose probability is known exactly (p, the prior's), so

    E[T] = p E[T | passable] + (1 - p) E[T | impassable]

is estimated by each stratum's sample mean weighted by p and 1 - p. Given at least one world
in each stratum the estimate is unbiased at every sample size (each stratum's worlds are an
i.i.d. sample of it); with a stratum empty there is no estimate (NaN, and the table says so
plainly) rather than a biased one. The interval has variance ``sum(w_h^2 s_h^2 / n_h)`` and
Student's t with the degrees of freedom of the smallest stratum that has any spread
(``n_h - 1``; Hsu's choice): Welch-Satterthwaite's estimated degrees of freedom cover only
92 % at p 0.9 with 20 worlds (two or three detours carry most of the variance), this covers at
least 95 % at every N simulated. With a single world in a stratum its spread is unknown and so
is the interval (infinite). ``tests/edges/test_small_sweeps.py`` checks the coverage by
simulation at small N.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from scipy import stats

__all__ = ["CONTROL_MIN_SAMPLES", "STRATA", "MeanCI"]

#: The strata of :meth:`MeanCI.stratified`, in the order of :attr:`MeanCI.strata`.
STRATA = ("passable", "impassable")

#: Fewest worlds at one p for which the control variate is used (else the plain mean).
CONTROL_MIN_SAMPLES = 30


@dataclass(frozen=True, slots=True)
class MeanCI:
    """A sample mean with the half-width of its 95% confidence interval (Student's t)."""

    mean: float
    half_width: float
    n: int
    strata: tuple[int, int] | None = None
    """Worlds in each of :data:`STRATA` (a stratified mean only)."""

    @property
    def empty_strata(self) -> tuple[str, ...]:
        """The strata without a world (a stratified mean is then NaN)."""
        if self.strata is None:
            return ()
        return tuple(name for name, count in zip(STRATA, self.strata, strict=True) if not count)

    @classmethod
    def of(cls, values: Iterable[float]) -> MeanCI:
        data = np.fromiter(values, dtype=np.float64)
        n = data.size
        if n == 0:
            return cls(math.nan, math.nan, 0)
        mean = float(data.mean())
        if n == 1:
            return cls(mean, math.inf, 1)
        sem = float(data.std(ddof=1)) / math.sqrt(n)
        return cls(mean, float(stats.t.ppf(0.975, n - 1)) * sem, n)

    @classmethod
    def controlled(
        cls,
        values: Iterable[float],
        control: Iterable[float],
        control_mean: float,
        *,
        min_samples: int = CONTROL_MIN_SAMPLES,
    ) -> MeanCI:
        """The mean of ``values`` with a control variate whose expectation is ``control_mean``.

        ``values - b (control - control_mean)`` with the least-squares ``b``: the same
        expectation, a far narrower interval when ``control`` explains much of the spread
        (the residual's Student-t interval, n - 2 degrees of freedom). Below ``min_samples``
        values the plain mean is returned: ``b`` estimated from a handful of worlds can move
        the mean far off while the interval, which ignores the error of ``b``, stays narrow.
        """
        y = np.fromiter(values, dtype=np.float64)
        c = np.fromiter(control, dtype=np.float64)
        n = y.size
        spread = float(np.var(c)) if n else 0.0
        if n < max(min_samples, 3) or spread == 0.0:
            return cls.of(y)
        b = float(np.mean((c - c.mean()) * (y - y.mean()))) / spread
        adjusted = y - b * (c - control_mean)
        sem = float(np.std(y - b * c, ddof=2)) / math.sqrt(n)
        return cls(float(adjusted.mean()), float(stats.t.ppf(0.975, n - 2)) * sem, n)

    @classmethod
    def stratified(cls, values: Iterable[float], passable: Iterable[bool], p: float) -> MeanCI:
        """The mean of ``values`` over strata of known weights: ``p`` where ``passable``.

        See the module: unbiased given a world in each stratum, NaN when one has none (unless
        its weight is 0), a t interval on the smallest spread stratum's degrees of freedom
        (infinite with one world in a stratum).
        """
        y = np.fromiter(values, dtype=np.float64)
        mask = np.fromiter(passable, dtype=bool, count=y.size)
        groups = (y[mask], y[~mask])
        weights = (p, 1.0 - p)
        strata = (int(groups[0].size), int(groups[1].size))
        if any(g.size == 0 and w > 0.0 for g, w in zip(groups, weights, strict=True)):
            return cls(math.nan, math.nan, y.size, strata)
        used = [(g, w) for g, w in zip(groups, weights, strict=True) if w > 0.0]
        mean = sum(w * float(g.mean()) for g, w in used)
        if any(g.size < 2 for g, _w in used):
            return cls(mean, math.inf, y.size, strata)
        parts = [w * w * float(g.var(ddof=1)) / g.size for g, w in used]
        variance = sum(parts)
        if variance == 0.0:
            return cls(mean, 0.0, y.size, strata)
        dof = min(g.size - 1 for a, (g, _w) in zip(parts, used, strict=True) if a > 0.0)
        half = float(stats.t.ppf(0.975, dof)) * math.sqrt(variance)
        return cls(mean, half, y.size, strata)

    def scaled(self, factor: float) -> MeanCI:
        return MeanCI(self.mean * factor, self.half_width * factor, self.n, self.strata)
