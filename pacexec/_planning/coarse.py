"""The coarse pass and charging on a schedule, shared by sliced and prepared episodes.

Both belong to planning while acting (docs/model.md, section 7): :func:`coarse_incumbent` guesses
the likely incumbent of a cycle 0 cheaply (:mod:`.slicing` evaluates it first, :mod:`.prepare`
prepares it for the episode after an "unknown" outcome), and :class:`Schedule` charges a
sequence of modelled computations against absolute deadlines.
"""

from __future__ import annotations

import asyncio
import math
from collections.abc import Callable
from typing import TypeVar

import numpy as np
from numpy.typing import NDArray

from .._clock import compute
from .._model.world import (
    POSITION_TOLERANCE,
    Belief,
    World,
    feasible_cost,
    look_cost,
    outcomes,
    prob_passable,
)
from .settings import PlannerSettings

__all__ = ["Schedule", "coarse_costs", "coarse_evaluations", "coarse_incumbent"]

T = TypeVar("T")
FloatArray = NDArray[np.float64]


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
    xs = grid[grid >= origin - POSITION_TOLERANCE]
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
    best = int(np.argmin(cost[:-1])) if xs.size > 1 else xs.size - 1
    if xs.size == 1 or not cost[best] < cost[-1]:
        return float(xs[-1])
    return float(xs[best])


def coarse_evaluations(settings: PlannerSettings, candidates: int) -> int:
    """Evaluations charged for a coarse pass over ``candidates`` noisy candidates.

    Two normal CDFs a candidate against about 2K + 2 for one (bin x action) evaluation.
    """
    return math.ceil(2 * candidates / (2 * settings.n_bins + 2)) if candidates > 0 else 0


class Schedule:
    """Modelled charges booked back to back from the first one: each call ends at the loop
    time at which the work so far would end, not ``cost`` after it began.

    On the virtual clock this is the same as one ``compute(work, cost=cost)`` after another
    (to the nanosecond). On the wall clock a sleep ends a little late (about 0.1 % plus the
    scheduler's latency); with some twenty slices an episode, relative sleeps would add that
    up, so the slices keep to the schedule instead and reports come at the virtual instants.
    The work itself runs through :func:`pacexec._clock.compute` (a worker thread on the wall
    clock).
    """

    __slots__ = ("_booked", "_start")

    def __init__(self) -> None:
        self._start: float | None = None
        self._booked = 0.0

    async def charge(self, work: Callable[[], T], cost: float) -> T:
        """Run ``work`` and let the clock reach the end of the booked ``cost``."""
        loop = asyncio.get_running_loop()
        if self._start is None:
            self._start = loop.time()
        self._booked += cost
        result = await compute(work, cost=0.0)
        delay = self._start + self._booked - loop.time()
        if delay > 0.0:
            await asyncio.sleep(delay)
        return result
