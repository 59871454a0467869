"""``run()``: a coroutine on the virtual clock or on a wall-clock loop that keeps its instants."""

from __future__ import annotations

import asyncio
import functools
import math
import selectors
from collections.abc import Callable, Coroutine
from typing import Any, Literal, TypeVar

from .loop import DEFAULT_HOLD_TIMEOUT, DEFAULT_MAX_IDLE_ITERATIONS, VirtualEventLoop

__all__ = ["WALL_MAX_WAIT", "WALL_POLL_BEFORE", "run", "wall_event_loop"]

T = TypeVar("T")

_CLOCKS = ("virtual", "wall")


def run(
    main: Coroutine[Any, Any, T],
    *,
    clock: Literal["virtual", "wall"] = "virtual",
    start: float = 0.0,
    max_idle_iterations: int = DEFAULT_MAX_IDLE_ITERATIONS,
    hold_timeout: float | None = DEFAULT_HOLD_TIMEOUT,
    debug: bool = False,
) -> T:
    """Run ``main`` like :func:`asyncio.run`, on the virtual clock or on asyncio's own loop.

    ``start``, ``max_idle_iterations`` and ``hold_timeout`` (the real seconds outside work may
    hold time without calling back before :class:`~pacexec.DeadlockError`; None: for ever)
    configure the virtual clock; with ``clock="wall"`` they must keep their defaults. Like
    :func:`asyncio.run`, it refuses to start inside a running event loop (``await main`` there
    instead): one :class:`RuntimeError`, and ``main`` is closed, so it warns of nothing.
    """
    if _running_loop() is not None:
        _discard(main)
        raise RuntimeError(
            "pacexec.run() cannot be called from a running event loop; await the coroutine "
            "there instead"
        )
    if clock not in _CLOCKS:
        _discard(main)
        raise ValueError(f"clock must be one of {_CLOCKS}, got {clock!r}")
    factory: Callable[[], asyncio.AbstractEventLoop]
    if clock == "virtual":
        factory = functools.partial(
            VirtualEventLoop,
            start,
            max_idle_iterations=max_idle_iterations,
            hold_timeout=hold_timeout,
        )
    elif (start, max_idle_iterations, hold_timeout) != (
        0.0,
        DEFAULT_MAX_IDLE_ITERATIONS,
        DEFAULT_HOLD_TIMEOUT,
    ):
        _discard(main)
        raise ValueError(
            f"start, max_idle_iterations and hold_timeout apply to clock='virtual' only, got "
            f"{start=}, {max_idle_iterations=}, {hold_timeout=} with clock='wall'"
        )
    else:
        factory = wall_event_loop
    with asyncio.Runner(debug=debug, loop_factory=factory) as runner:
        return runner.run(main)


#: The longest a wall-clock loop blocks in one wait for I/O when a timer is pending [s].
WALL_MAX_WAIT = 0.01

#: How long before a timer's instant the wall-clock loop stops blocking and polls [s].
WALL_POLL_BEFORE = 0.0015


class _ShortWaitSelector(selectors.DefaultSelector):
    """The default selector, but it waits at most :data:`WALL_MAX_WAIT` while timers pend,
    and polls for the last :data:`WALL_POLL_BEFORE` before a timer's instant.

    Two kernel habits make asyncio's timers fire late, and on a long mission every later
    instant is counted from a late one:

    - Linux lets a blocking ``epoll_wait`` overrun its timeout by up to 0.1 % of it (timer
      slack): about 1 ms late per second waited (measured: 40-100 ms behind the virtual
      clock's instants after 40-110 s). Waiting in short slices keeps each overrun to
      microseconds.
    - ``epoll_wait`` counts whole milliseconds, and :mod:`selectors` rounds a timeout up to the
      next one, so each timer fires up to 1 ms late (0.5 ms on average: 20-40 ms over the
      40-80 timed waits of a 100 s mission). Near a timer's instant the selector therefore
      blocks only for the whole milliseconds that end before it, then polls (``select(0)``)
      until the instant: at most :data:`WALL_POLL_BEFORE` of busy waiting per timer.

    ``clock`` is the loop's own clock (:meth:`asyncio.AbstractEventLoop.time`), set by
    :func:`wall_event_loop`; without it the selector only cuts waits short. An idle loop with
    no timer still blocks for as long as it likes.
    """

    clock: Callable[[], float] | None = None

    def select(self, timeout: float | None = None) -> list[tuple[selectors.SelectorKey, int]]:
        clock = self.clock
        if timeout is None or timeout <= 0.0:
            return super().select(timeout)
        if clock is None or timeout > WALL_MAX_WAIT + WALL_POLL_BEFORE:
            return super().select(min(timeout, WALL_MAX_WAIT))
        deadline = clock() + timeout
        block = timeout - WALL_POLL_BEFORE
        if block >= 0.001:
            events = super().select(math.floor(block * 1e3) * 1e-3)  # whole ms: not rounded up
            if events:
                return events
        events = super().select(0)
        while not events and clock() < deadline:
            events = super().select(0)
        return events


def wall_event_loop() -> asyncio.AbstractEventLoop:
    """asyncio's selector event loop on the wall clock, with timers that keep their instants.

    This is what ``run(clock="wall")`` runs on: an ordinary
    :class:`asyncio.SelectorEventLoop` whose selector waits in slices of at most
    :data:`WALL_MAX_WAIT` seconds and polls for the last :data:`WALL_POLL_BEFORE` before a
    timer (see :class:`_ShortWaitSelector`).
    """
    selector = _ShortWaitSelector()
    loop = asyncio.SelectorEventLoop(selector)
    selector.clock = loop.time
    return loop


def _running_loop() -> asyncio.AbstractEventLoop | None:
    try:
        return asyncio.get_running_loop()
    except RuntimeError:
        return None


def _discard(main: object) -> None:
    """Close a coroutine that will not run, so it warns of nothing."""
    close = getattr(main, "close", None)
    if callable(close):
        close()
