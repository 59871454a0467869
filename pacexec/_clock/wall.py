"""The wall clock's event loop: asyncio's selector loop, with timers that keep their instants."""

from __future__ import annotations

import asyncio
import math
import selectors
from collections.abc import Callable

__all__ = ["WALL_MAX_WAIT", "WALL_POLL_BEFORE", "wall_event_loop"]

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
