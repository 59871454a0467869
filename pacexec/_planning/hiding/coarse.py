"""The coarse pass, shared by sliced and prepared episodes.

It belongs to planning while acting (docs/model.md, section 7): :func:`coarse_incumbent` guesses
the likely incumbent of a cycle 0 cheaply (:mod:`.slicing` evaluates it first, :mod:`.prepare`
prepares it for the episode after an "unknown" outcome).
"""

from __future__ import annotations

import math
from typing import TypeVar

import numpy as np
from numpy.typing import NDArray

from ..._model.world import (
    Belief,
    World,
    feasible_cost,
    look_cost,
    outcomes,
    prob_passable,
)
from ..incumbent import keep_incumbent
from ..settings import PlannerSettings

__all__ = ["coarse_costs", "coarse_evaluations", "coarse_incumbent", "corridor_of"]

T = TypeVar("T")
FloatArray = NDArray[np.float64]


def corridor_of(world: object) -> World:
    """``world`` as the corridor: the hiding machinery (the coarse pass, the sliced first
    cycle's brackets by grid index, the preparation) is written for the corridor's line so far;
    on a map, plan with :class:`~pacexec.AnytimePlanner` (strategies that need no slices)."""
    if not isinstance(world, World):
        raise TypeError(
            f"planning while acting (sliced cycles, preparation) runs on the corridor only so "
            f"far; got a {type(world).__name__}: use AnytimePlanner and a strategy without slices"
        )
    return world


def coarse_costs(
    world: World, origin: float, belief: Belief, settings: PlannerSettings
) -> tuple[FloatArray, FloatArray]:
    """(candidate points, coarse C_temp) for the grid points at or ahead of ``origin``.

    The unknown outcome of observing at x is priced as one bin: F(x, q) with
    q = clip((p(b) - P(passable at x)) / P(unknown at x), 0, 1) (classifications taken as
    right). x* (last) gets its exact feasible plan. Costs count from ``origin``; the outcome
    probabilities and costs are the model's own (:func:`~pacexec._model.world.outcomes`,
    :func:`~pacexec._model.world.look_cost`, :func:`~pacexec._model.world.feasible_cost`).
    """
    grid = settings.grid(world)
    xs = grid[world.ahead(origin, grid)]
    if xs.size == 0:
        xs = grid[-1:]
    noisy = xs[:-1]
    p = float(prob_passable(world, belief.mu, belief.sigma))
    f_root = float(feasible_cost(world, origin, p))
    if noisy.size == 0:
        return xs, np.array([f_root])
    out = outcomes(world, belief.mu, belief.sigma, noisy)
    q = np.clip((p - out.p_pass) / np.maximum(out.p_unknown, 1e-300), 0.0, 1.0)
    cost = look_cost(world, origin, noisy, out.p_pass, out.p_imp) + out.p_unknown * (
        feasible_cost(world, noisy, q)
    )
    return xs, np.append(cost, f_root)


def coarse_incumbent(
    world: World, origin: float, belief: Belief, settings: PlannerSettings
) -> float:
    """The coarse pass's FP*: its cheapest noisy candidate if cheaper than x*, else x*."""
    xs, cost = coarse_costs(world, origin, belief, settings)
    return float(xs[keep_incumbent(cost, np.ones(xs.size, dtype=bool), xs.size - 1)])


def coarse_evaluations(settings: PlannerSettings, candidates: int) -> int:
    """Evaluations charged for a coarse pass over ``candidates`` noisy candidates.

    Two normal CDFs a candidate against about 2K + 2 for one (bin x action) evaluation.
    """
    return math.ceil(2 * candidates / (2 * settings.n_bins + 2)) if candidates > 0 else 0
