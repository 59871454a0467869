"""Seeded Monte Carlo missions of the 2-D one-gate policy: the check that the DP's value is right.

A simulated mission samples the gate's width from the root belief, measures with the map's
noise (z = w + e, e ~ N(0, s^2), exact where s = 0), classifies by the one rule of
:mod:`pacexec._model.classification`, and follows :meth:`OptimalPolicy2D.next_action` after
each unknown outcome, the hallway included; the mean of the mission times estimates the
policy's expected cost. The generator is passed in: nothing here seeds anything.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import ndtr

from ..._model.classification import classify_arrays
from ..._model.world import posterior
from .policy import HALLWAY, OptimalPolicy2D

__all__ = ["MonteCarlo2D", "PolicyMissions2D", "estimate_cost", "simulate_missions2d"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
BoolArray = NDArray[np.bool_]

#: The normal quantile of a two-sided 95 % confidence interval.
_Z95 = 1.959963984540054


@dataclass(frozen=True, slots=True)
class PolicyMissions2D:
    """Seeded Monte Carlo missions of a 2-D policy (:func:`simulate_missions2d`), one entry each."""

    costs: FloatArray
    """Mission time [s]."""
    looks: IntArray
    """Looks made, the decisive one included."""
    hallway: BoolArray
    """Whether the mission took the hallway without a decisive look (at once, or after an
    unknown outcome; section 9)."""
    widths: FloatArray
    """The true gate widths sampled (or given) [m]."""


@dataclass(frozen=True, slots=True)
class MonteCarlo2D:
    """A Monte Carlo estimate of a policy's expected cost against the DP's value."""

    mean: float
    """The estimate [s] (with the control variate when it was used)."""
    half_width: float
    """Half-width of its 95 % confidence interval [s]."""
    n_missions: int
    """Missions simulated."""
    value: float
    """The DP's value [s] the estimate checks."""

    @property
    def relative_error(self) -> float:
        """(mean - value) / value."""
        return (self.mean - self.value) / self.value

    @property
    def relative_half_width(self) -> float:
        """half_width / value: the check's resolution."""
        return self.half_width / self.value


def simulate_missions2d(
    policy: OptimalPolicy2D,
    rng: np.random.Generator,
    n_missions: int,
    *,
    position: ArrayLike | None = None,
    widths: ArrayLike | None = None,
    true_outcomes: bool = False,
) -> PolicyMissions2D:
    """``n_missions`` simulated missions following ``policy`` from ``position`` (default the
    start).

    Widths come from the policy's root belief (or ``widths``, one per mission). Costs follow
    the model, as the DP does: a classification's outcome is paid (pass or hallway from the
    look point). With ``true_outcomes`` the true width decides instead (section 8): a robot
    that classified "passable" while w <= W drives to the entry, finds the gate too narrow
    and takes the hallway from there; that mean is not what the DP minimises.
    """
    problem = policy.problem
    origin = problem.map.start if position is None else position
    belief = policy.belief
    if widths is None:
        w = rng.normal(belief.mu, belief.sigma, n_missions)
    else:
        w = np.asarray(widths, dtype=np.float64)
        if w.shape != (n_missions,):
            raise ValueError(f"widths must have shape ({n_missions},); got {w.shape}")
    looks = np.zeros(n_missions, dtype=np.intp)
    first = policy.first_action(origin)
    if first == HALLWAY:
        total = np.full(n_missions, problem.hallway_from(origin))
        return PolicyMissions2D(total, looks, np.ones(n_missions, dtype=bool), w)
    hallway = np.zeros(n_missions, dtype=bool)
    total = np.full(n_missions, float(problem.travel_from(origin)[first]))
    where = np.full(n_missions, first, dtype=np.intp)
    mu = np.full(n_missions, belief.mu)
    sigma = np.full(n_missions, belief.sigma)
    active = np.arange(n_missions)
    width = problem.robot_width
    while active.size:
        look = where[active]
        s = problem.noise[look]
        z = w[active] + s * rng.standard_normal(active.size)
        mu1, s1 = posterior(mu[active], sigma[active], z, s)
        total[active] += problem.t_obs
        looks[active] += 1
        passable, impassable = classify_arrays(problem, mu1, s1)
        through = active[passable]
        total[through] += problem.pass_cost[look[passable]]
        if true_outcomes:
            wrong = passable & (w[active] <= width)
            missed = active[wrong]
            # Instead of crossing: on to the entry, then the hallway from there.
            total[missed] += (
                problem.to_entry[look[wrong]]
                + problem.entry_detour
                - problem.pass_cost[look[wrong]]
            )
        total[active[impassable]] += problem.detour[look[impassable]]
        unknown = ~(passable | impassable)
        active, look = active[unknown], look[unknown]
        mu[active], sigma[active] = mu1[unknown], s1[unknown]
        if not active.size:
            break
        chosen = np.empty(active.size, dtype=np.intp)
        for start in range(0, active.size, 256):
            block = slice(start, start + 256)
            chosen[block] = policy.next_action(look[block], mu[active[block]], sigma[active[block]])
        leave = chosen == HALLWAY
        # The hallway from where the robot stands ends the mission without another look.
        total[active[leave]] += problem.detour[look[leave]]
        hallway[active[leave]] = True
        stay = ~leave
        active, look, chosen = active[stay], look[stay], chosen[stay]
        total[active] += problem.travel[look, chosen]
        where[active] = chosen
    return PolicyMissions2D(total, looks, hallway, w)


def estimate_cost(
    policy: OptimalPolicy2D,
    rng: np.random.Generator,
    n_missions: int,
    *,
    position: ArrayLike | None = None,
    control_variate: bool = True,
) -> MonteCarlo2D:
    """The policy's expected cost by ``n_missions`` seeded missions, with a 95 % CI.

    With ``control_variate`` functions of the sampled width whose means are known exactly
    (the passability 1[w > W] - p, the standardised width t and t^2 - 1) remove most of the
    variance: the estimate is the intercept of the least-squares fit of cost on them
    (consistent as n grows; the CI is the residuals').
    """
    missions = simulate_missions2d(policy, rng, n_missions, position=position)
    costs = missions.costs
    value = policy.root_value(position)
    if n_missions < 2:
        return MonteCarlo2D(float(costs.mean()), math.inf, n_missions, value)
    if control_variate:
        controls = _controls(policy, missions.widths)
        # Ordinary least squares of cost on the centred controls; the intercept is the
        # estimate, the residuals' spread its error.
        design = np.column_stack([np.ones(n_missions), controls])
        coef, *_ = np.linalg.lstsq(design, costs, rcond=None)
        residual = costs - design @ coef
        mean = float(coef[0])
        sd = float(np.sqrt(residual @ residual / (n_missions - design.shape[1])))
    else:
        mean = float(costs.mean())
        sd = float(costs.std(ddof=1))
    return MonteCarlo2D(mean, _Z95 * sd / math.sqrt(n_missions), n_missions, value)


def _controls(policy: OptimalPolicy2D, widths: FloatArray) -> FloatArray:
    """(n, 3) control variates of zero mean under the root belief."""
    belief = policy.belief
    width = policy.problem.robot_width
    p = float(ndtr((belief.mu - width) / belief.sigma))
    t = (widths - belief.mu) / belief.sigma
    return np.column_stack([(widths > width) - p, t, t**2 - 1.0])
