"""The one place a planner charges its compute time to the clock (``PlannerSettings.timing``).

``modelled``: tau x evaluations, deterministic (kept to a :class:`Schedule` when one is given);
``none``: planning takes no time (the oracle); ``measured``: the CPU time the work really used,
times ``factor``. The planner's cycles, its slices and the preparation of the next episode all
charge through :func:`charge`.
"""

from __future__ import annotations

import asyncio
from collections.abc import Callable
from typing import TypeVar

from .._clock import compute
from .settings import PlannerSettings

__all__ = ["Schedule", "charge"]

T = TypeVar("T")


async def charge(
    settings: PlannerSettings,
    work: Callable[[], T],
    cost: float,
    schedule: Schedule | None = None,
) -> tuple[T, float]:
    """Run ``work`` and charge the clock per ``settings.timing``: (its result, the charge [s]).

    ``cost`` is the modelled charge (tau x evaluations); ``schedule`` books modelled charges
    back to back (:class:`Schedule`).
    """
    if settings.timing == "modelled":
        if schedule is None:
            return await compute(work, cost=cost), cost
        return await schedule.charge(work, cost), cost
    if settings.timing == "none":
        return await compute(work, cost=0.0), 0.0
    loop = asyncio.get_running_loop()
    began = loop.time()
    result = await compute(work, factor=settings.factor)
    return result, loop.time() - began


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
