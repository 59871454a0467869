"""Charging computation to the clock: modelled (a cost) or measured (CPU time x a factor)."""

from __future__ import annotations

import asyncio
import contextlib
import math
import signal
import threading
import time
from collections.abc import Callable, Iterator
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
    the charge; Ctrl-C raises :class:`KeyboardInterrupt` inside ``fn`` at once (under
    :class:`asyncio.Runner`, whose own handler would wait for ``fn`` to return). On the wall
    clock ``fn`` runs in a worker thread, so other tasks keep running, then the call waits out
    what remains of the charge. If ``fn`` raises, so does this call, uncharged. Cancellation
    while waiting propagates (a worker thread still runs ``fn`` out).
    """
    if (cost is None) == (factor is None):
        raise TypeError(f"compute() takes exactly one of cost and factor, got {cost=}, {factor=}")
    scale = _checked("factor", factor) if factor is not None else 0.0
    fixed = _checked("cost", cost) if cost is not None else 0.0  # seconds
    loop = asyncio.get_running_loop()
    if isinstance(loop, VirtualEventLoop):
        with _interruptible():
            result, cpu = _measured(fn)
        await asyncio.sleep(fixed + scale * cpu)
        return result
    began = loop.time()
    result, cpu = await asyncio.to_thread(_measured, fn)
    remaining = fixed + scale * cpu - (loop.time() - began)
    if remaining > 0:
        await asyncio.sleep(remaining)
    return result


@contextlib.contextmanager
def _interruptible() -> Iterator[None]:
    """Ctrl-C interrupts the code inside at once, in place of asyncio.Runner's handler.

    That handler only cancels the main task, which happens when the loop next runs: after a
    long computation inline. Python's own handler raises KeyboardInterrupt between two
    bytecodes; the loop and the Runner then end the mission as on a second Ctrl-C.
    """
    handler = signal.getsignal(signal.SIGINT)
    runner = getattr(getattr(handler, "func", handler), "__self__", None)  # a partial in 3.11
    if threading.current_thread() is not threading.main_thread() or not isinstance(
        runner, asyncio.Runner
    ):
        yield  # not the Runner's (another thread, or the program's own handler): left alone
        return
    signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, handler)


def _measured(fn: Callable[[], T]) -> tuple[T, float]:
    began = time.thread_time()  # CPU time of this thread: measuring compute, not telling time
    result = fn()
    return result, time.thread_time() - began


def _checked(name: str, value: float) -> float:
    if not 0.0 <= value < math.inf:
        raise ValueError(f"{name} must be finite and >= 0, got {value!r}")
    return value
