"""Sample means with Student-t 95 % intervals, plain or with a control variate."""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from scipy import stats

__all__ = ["CONTROL_MIN_SAMPLES", "MeanCI"]

#: Fewest worlds at one p for which the control variate is used (else the plain mean).
CONTROL_MIN_SAMPLES = 30


@dataclass(frozen=True, slots=True)
class MeanCI:
    """A sample mean with the half-width of its 95% confidence interval (Student's t)."""

    mean: float
    half_width: float
    n: int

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

    def scaled(self, factor: float) -> MeanCI:
        return MeanCI(self.mean * factor, self.half_width * factor, self.n)
