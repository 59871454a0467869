"""Beliefs about a gate's width, and their kernels: the same in every world.

A belief is Gaussian, N(mu, sigma^2) (docs/model.md, section 1). A look with noise s updates it
(:func:`posterior`, the variance update written once in :func:`posterior_variance`), and the
probability that the robot passes is P(w > W) (:func:`prob_passable`). A world supplies only
the noise of a look from a point and W; the corridor's module and a map's share these.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import ndtr

__all__ = [
    "Belief",
    "Outcomes",
    "check_belief",
    "look_outcomes",
    "posterior",
    "posterior_variance",
    "prob_passable",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class Belief:
    """A Gaussian belief N(mu, sigma^2) about the gate width [m]."""

    mu: float
    sigma: float


def check_belief(belief: Belief) -> None:
    """Raise ValueError unless ``belief`` has a finite mean and a finite positive sigma."""
    if not (math.isfinite(belief.mu) and math.isfinite(belief.sigma) and belief.sigma > 0.0):
        raise ValueError(f"the belief needs a finite mu and a positive sigma; got {belief}")


def posterior_variance(
    sigma: FloatArray, s: FloatArray
) -> tuple[NDArray[np.bool_], FloatArray, FloatArray]:
    """(exact, safe s, s1^2) of a look with noise ``s`` from beliefs of sd ``sigma``: the one
    place the variance update 1/s1^2 = 1/sigma^2 + 1/s^2 is written (0 where s = 0, exact;
    ``safe s`` is s with 1 where exact, so that callers may divide by it)."""
    exact = s == 0.0
    safe_s = np.where(exact, 1.0, s)
    var1 = np.where(exact, 0.0, 1.0 / (1.0 / sigma**2 + 1.0 / safe_s**2))
    return exact, safe_s, var1


def posterior(
    mu: ArrayLike, sigma: ArrayLike, z: ArrayLike, s: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """Posterior (mu1, s1) after measuring ``z`` with noise ``s``; ``s == 0`` is exact."""
    mu_a, sigma_a, z_a, s_a = np.broadcast_arrays(
        *(np.asarray(v, dtype=np.float64) for v in (mu, sigma, z, s))
    )
    exact, safe_s, var1 = posterior_variance(sigma_a, s_a)
    mu1 = np.where(exact, z_a, var1 * (mu_a / sigma_a**2 + z_a / safe_s**2))
    return mu1, np.sqrt(var1)


class _Robot(Protocol):
    @property
    def robot_width(self) -> float: ...


def prob_passable(world: _Robot, mu: ArrayLike, sigma: ArrayLike) -> FloatArray:
    """p(b) = P(w > W | b) for a Gaussian belief (a point mass where sigma == 0)."""
    mu_a = np.asarray(mu, dtype=np.float64)
    sigma_a = np.asarray(sigma, dtype=np.float64)
    margin = mu_a - world.robot_width
    with np.errstate(divide="ignore", invalid="ignore"):
        smooth = ndtr(margin / np.where(sigma_a > 0.0, sigma_a, 1.0))
    return np.asarray(np.where(sigma_a > 0.0, smooth, (margin > 0.0) * 1.0), dtype=np.float64)


@dataclass(frozen=True, slots=True)
class Outcomes:
    """The three outcomes of observing at x from belief N(mu, sigma^2), before observing.

    All fields broadcast to the same shape. ``z_lo``/``z_hi`` bound the measurements that leave
    the state unknown; ``pred_sd`` is the standard deviation of the predictive z ~ N(mu, sigma^2
    + s^2); ``s1`` the posterior standard deviation (the same for every z).
    """

    p_pass: FloatArray
    p_imp: FloatArray
    p_unknown: FloatArray
    z_lo: FloatArray
    z_hi: FloatArray
    pred_sd: FloatArray
    s1: FloatArray


def look_outcomes(
    width: float, k: float, mu: ArrayLike, sigma: ArrayLike, s: ArrayLike
) -> Outcomes:
    """Closed-form outcome probabilities and unknown z-interval of a look with noise ``s``
    (0: exact) from belief N(mu, sigma^2), for a robot of width ``width`` and the
    classification's ``k``.

    The posterior mean is linear in z, mu1 = s1^2 (mu/sigma^2 + z/s^2), so "passable"
    (mu1 - k s1 > W) is z > z_hi and "impassable" (mu1 + k s1 < W) is z < z_lo with
    z_hi = s^2 ((W + k s1)/s1^2 - mu/sigma^2) and z_lo likewise with -k.
    """
    mu_a, sigma_a, s_a = np.broadcast_arrays(
        np.asarray(mu, dtype=np.float64),
        np.asarray(sigma, dtype=np.float64),
        np.asarray(s, dtype=np.float64),
    )
    exact, safe_s, var1 = posterior_variance(sigma_a, s_a)
    s1 = np.sqrt(var1)
    safe_var1 = np.where(exact, 1.0, var1)
    z_hi = np.where(exact, width, safe_s**2 * ((width + k * s1) / safe_var1 - mu_a / sigma_a**2))
    z_lo = np.where(exact, width, safe_s**2 * ((width - k * s1) / safe_var1 - mu_a / sigma_a**2))
    pred_sd = np.sqrt(sigma_a**2 + s_a**2)
    cdf_hi = ndtr((z_hi - mu_a) / pred_sd)
    cdf_lo = ndtr((z_lo - mu_a) / pred_sd)
    p_pass = 1.0 - cdf_hi
    p_imp = cdf_lo
    p_unknown = np.maximum(cdf_hi - cdf_lo, 0.0)
    return Outcomes(p_pass, p_imp, p_unknown, z_lo, z_hi, pred_sd, s1)
