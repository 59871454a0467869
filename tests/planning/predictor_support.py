"""A helper of the predictor's tests: random improvement data sets."""

from __future__ import annotations

import numpy as np

from pacexec import DataSet


def random_data(rng: np.random.Generator, n: int, p_range: tuple[float, float] = (0, 1)) -> DataSet:
    """``n`` random nodes: gamma dC_ub, uniform sigma^2 and p, improvement below dC_ub / 2."""
    dc_ub = rng.gamma(2.0, 2.0, n)
    return DataSet(
        dc_ub=dc_ub,
        sigma2=rng.uniform(1e-4, 4e-2, n),
        p=rng.uniform(*p_range, n),
        improvement=dc_ub * rng.uniform(0.0, 0.5, n),
        params={"source": "test"},
    )
