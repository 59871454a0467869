"""What an observation tells the robot: the paper's Fig. 4, the one place the rule is written.

:func:`classify_arrays` holds the rule, for whole arrays of beliefs at once (the Monte Carlo
simulators classify thousands of missions a step); :func:`classify` is the same rule for one
belief, so the executive and the simulators cannot disagree.
"""

from __future__ import annotations

from typing import Literal, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .belief import Belief

__all__ = ["Classification", "classify", "classify_arrays"]

Classification = Literal["passable", "impassable", "unknown"]
"""What an observation tells the robot about the gate (the paper's Fig. 4)."""

BoolArray = NDArray[np.bool_]


class Thresholds(Protocol):
    """What the rule needs of a world: the robot's width W and the confidence multiplier k."""

    @property
    def robot_width(self) -> float: ...

    @property
    def k(self) -> float: ...


def classify_arrays(
    world: Thresholds, mu: ArrayLike, sigma: ArrayLike
) -> tuple[BoolArray, BoolArray]:
    """(passable, impassable) masks of the beliefs N(mu, sigma^2), broadcast together.

    Passable where mu - k sigma > W, impassable where mu + k sigma < W, unknown where neither
    (the boundaries are strict). A width known exactly (``sigma == 0``, after observing at x*)
    is never unknown: a gate exactly as wide as the robot does not let it through, so it is
    impassable.
    """
    mu_a = np.asarray(mu, dtype=np.float64)
    sigma_a = np.asarray(sigma, dtype=np.float64)
    margin = world.k * sigma_a
    passable: BoolArray = mu_a - margin > world.robot_width
    impassable: BoolArray = (mu_a + margin < world.robot_width) | ((sigma_a == 0.0) & ~passable)
    return passable, impassable


def classify(world: Thresholds, belief: Belief) -> Classification:
    """The classification of one belief (:func:`classify_arrays`, the rule, for one)."""
    passable, impassable = classify_arrays(world, belief.mu, belief.sigma)
    if passable:
        return "passable"
    if impassable:
        return "impassable"
    return "unknown"
