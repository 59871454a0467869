"""Seeded Monte Carlo missions of the optimal policy: the check that the DP's value is right.

The simulated robot samples a width, measures with the model's noise, classifies by the one
rule of :mod:`pacexec._model.classification` and follows :meth:`OptimalPolicy.next_index`
after each unknown outcome (the hallway :data:`~.policy.HALLWAY` included); the mean of its
mission times estimates the policy's expected cost, which the tests and
``benchmarks/optimal_convergence.py`` compare with the DP's value.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..._model.classification import classify_arrays
from ..._model.world import detour_cost, pass_cost, posterior, vision_sigma
from .policy import HALLWAY, OptimalPolicy

__all__ = ["PolicyMissions", "simulate_missions", "simulate_policy"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]


@dataclass(frozen=True, slots=True)
class PolicyMissions:
    """Seeded Monte Carlo missions of a policy (:func:`simulate_missions`), one entry each."""

    costs: FloatArray
    """Mission time [s]."""
    looks: IntArray
    """Observations made, the last (decisive) one included."""
    in_place: IntArray
    """Of those, looks in place: again at the grid point of the previous observation."""
    hallway: NDArray[np.bool_]
    """Whether the mission took the hallway without a decisive look: at once (no look at all)
    or after an unknown outcome (``world.detour_now``, docs/model.md section 10). Missions that
    detour after an "impassable" classification are not counted here."""


def simulate_policy(
    policy: OptimalPolicy,
    rng: np.random.Generator,
    n_missions: int,
    *,
    position: float | None = None,
    widths: ArrayLike | None = None,
    true_outcomes: bool = False,
) -> FloatArray:
    """Costs [s] of ``n_missions`` simulated missions following ``policy`` from ``position``.

    The costs of :func:`simulate_missions` (same arguments, same random stream): after an
    unknown outcome at x_i a mission looks next at x_i again (with ``policy.reobserve``) or
    ahead, as the policy chooses.
    """
    return simulate_missions(
        policy, rng, n_missions, position=position, widths=widths, true_outcomes=true_outcomes
    ).costs


def simulate_missions(
    policy: OptimalPolicy,
    rng: np.random.Generator,
    n_missions: int,
    *,
    position: float | None = None,
    widths: ArrayLike | None = None,
    true_outcomes: bool = False,
) -> PolicyMissions:
    """``n_missions`` simulated missions following ``policy`` from ``position``.

    Each mission samples the width w from the policy's root belief (or takes it from
    ``widths``, one per mission, for a caller that wants control variates or fixed gates);
    an observation at x returns z = w + e with e ~ N(0, s(x)^2) (exact at x*); the robot
    updates its posterior, classifies it as the executive does
    (:func:`~pacexec._model.classification.classify_arrays`) and pays pass(x) or detour(x)
    on a decision, else moves to the policy's next point: with ``policy.reobserve``
    that may be the point where it stands (a look in place: no travel, another t_obs and a
    fresh measurement), else it is strictly ahead; where the policy takes the hallway
    (:data:`~.policy.HALLWAY`, at the root or after an unknown outcome) the mission pays
    detour(x) from where it stands and ends, no look counted. Costs follow the model: the
    classification's outcome is paid, and the mean estimates the policy's expected cost.
    With ``true_outcomes`` the true width decides instead, as in a simulated mission (model
    page, section 1): a robot that wrongly classified "passable" drives to the gate, finds it
    too narrow and detours from there; that mean is not what the DP minimises.
    """
    world = policy.world
    grid = policy.grid
    origin = world.x0 if position is None else float(position)
    first = policy.first_index(origin)
    width = world.robot_width
    if widths is None:
        w = rng.normal(policy.belief.mu, policy.belief.sigma, n_missions)
    else:
        w = np.asarray(widths, dtype=np.float64)
        if w.shape != (n_missions,):
            raise ValueError(f"widths must have shape ({n_missions},); got {w.shape}")
    looks = np.zeros(n_missions, dtype=np.intp)
    in_place = np.zeros(n_missions, dtype=np.intp)
    if first == HALLWAY:
        # The hallway at once: every mission costs detour(origin), no look, no noise drawn.
        total = np.full(n_missions, float(detour_cost(world, origin)))
        return PolicyMissions(total, looks, in_place, np.ones(n_missions, dtype=bool))
    hallway = np.zeros(n_missions, dtype=bool)
    total = np.full(n_missions, (grid[first] - origin) / world.v_max)
    index = np.full(n_missions, first, dtype=np.intp)
    mu = np.full(n_missions, policy.belief.mu)
    sigma = np.full(n_missions, policy.belief.sigma)
    active = np.arange(n_missions)
    while active.size:
        x = grid[index[active]]
        s = vision_sigma(world, x)
        z = w[active] + s * rng.standard_normal(active.size)
        mu1, s1 = posterior(mu[active], sigma[active], z, s)
        total[active] += world.t_obs
        looks[active] += 1
        passable, impassable = classify_arrays(world, mu1, s1)
        total[active[passable]] += pass_cost(world, x[passable])
        if true_outcomes:
            # Drive on to the gate instead of through it, then detour from there.
            wrong = active[passable][w[active[passable]] <= width]
            total[wrong] += detour_cost(world, world.x_gate) - pass_cost(world, world.x_gate)
        total[active[impassable]] += detour_cost(world, x[impassable])
        unknown = ~(passable | impassable)
        active, mu1, s1 = active[unknown], mu1[unknown], s1[unknown]
        mu[active], sigma[active] = mu1, s1
        current = index[active]
        chosen = np.empty(active.size, dtype=np.intp)
        for here in np.unique(current):
            group = current == here
            chosen[group] = policy.next_index(int(here), mu1[group], s1[group])
        leave = chosen == HALLWAY
        # The hallway from where the robot stands ends the mission without another look.
        total[active[leave]] += detour_cost(world, grid[current[leave]])
        hallway[active[leave]] = True
        stay = ~leave
        active, current, chosen = active[stay], current[stay], chosen[stay]
        total[active] += (grid[chosen] - grid[current]) / world.v_max
        in_place[active] += chosen == current
        index[active] = chosen
    return PolicyMissions(total, looks, in_place, hallway)
