"""Charging computation to the clock: modelled (a cost) or measured (CPU time x a factor)."""

from __future__ import annotations

import asyncio
import math
import time
from collections.abc import Callable
from typing import TypeVar

from .loop import VirtualEventLoop

__all__ = ["charge", "compute"]

T = TypeVar("T")


async def charge(seconds: float) -> None:
    """This computation costs ``seconds``: the clock advances by them, as in a sleep.

    On the virtual clock time jumps (other tasks run meanwhile, as in any sleep); on the wall
    clock this sleeps.
    """
    await asyncio.sleep(_checked("seconds", seconds))


async def compute(
    fn: Callable[[], T], *, cost: float | None = None, factor: float | None = None
) -> T:
    """Run ``fn()`` and charge its time to the clock; give exactly one of ``cost`` and ``factor``.

    ``cost`` (modelled): the call takes ``cost`` seconds of loop time in all. ``factor``
    (measured): it takes ``factor`` times the CPU time ``fn`` really used, by
    :func:`time.thread_time` in the thread that ran it (so not deterministic).

    On the virtual clock ``fn`` runs inline, time frozen meanwhile, then the clock advances by
    the charge. On the wall clock ``fn`` runs in a worker thread, so other tasks keep running,
    then the call waits out what remains of the charge. If ``fn`` raises, so does this call,
    uncharged. Cancellation while waiting propagates (a worker thread still runs ``fn`` out).
    """
    if (cost is None) == (factor is None):
        raise TypeError(f"compute() takes exactly one of cost and factor, got {cost=}, {factor=}")
    scale = _checked("factor", factor) if factor is not None else 0.0
    fixed = _checked("cost", cost) if cost is not None else 0.0  # seconds
    loop = asyncio.get_running_loop()
    if isinstance(loop, VirtualEventLoop):
        result, cpu = _measured(fn)
        await asyncio.sleep(fixed + scale * cpu)
        return result
    began = loop.time()
    result, cpu = await asyncio.to_thread(_measured, fn)
    remaining = fixed + scale * cpu - (loop.time() - began)
    if remaining > 0:
        await asyncio.sleep(remaining)
    return result


def _measured(fn: Callable[[], T]) -> tuple[T, float]:
    began = time.thread_time()  # CPU time of this thread: measuring compute, not telling time
    result = fn()
    return result, time.thread_time() - began


def _checked(name: str, value: float) -> float:
    if not 0.0 <= value < math.inf:
        raise ValueError(f"{name} must be finite and >= 0, got {value!r}")
    return value
