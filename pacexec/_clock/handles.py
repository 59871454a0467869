"""The virtual loop's handles: ``asyncio.Handle`` and ``TimerHandle``, made for the hot path.

Every ``asyncio.sleep`` makes one timer and one handle (the task's wake-up), so they are made
the cheapest way CPython allows: the loop creates them bare (their ``__init__`` is
``object.__init__``, so no Python frame runs) and sets their fields itself, without asking
``loop.get_debug()`` as asyncio's own do. They are still ``asyncio.Handle`` and
``asyncio.TimerHandle`` instances, with the same fields, so asyncio and user code see no
difference.
"""

from __future__ import annotations

import asyncio
import contextvars
import heapq
import math
from typing import TYPE_CHECKING, Any

__all__ = ["NS", "NeverTimer", "ReadyHandle", "Timer", "seconds_to_ns", "sweep"]

NS = 1_000_000_000
"""Nanoseconds in a second: the virtual clock counts integer nanoseconds."""


def seconds_to_ns(seconds: float) -> int:
    """Seconds to integer nanoseconds, exact for any float (whole and fraction apart)."""
    whole = int(seconds)
    return whole * NS + round((seconds - whole) * NS)


class ReadyHandle(asyncio.Handle):
    """``asyncio.Handle``, made bare by the loop (``ReadyHandle()``), which sets its fields."""

    __slots__ = ()
    __init__ = object.__init__  # no frame: the loop fills the fields in
    if TYPE_CHECKING:
        _callback: Any
        _args: Any
        _context: contextvars.Context
        _loop: Any  # the VirtualEventLoop (not imported: the loop imports this module)
        _source_traceback: Any
        _repr: str | None


class Timer(ReadyHandle, asyncio.TimerHandle):
    """``asyncio.TimerHandle`` likewise, kept in the loop's bucket for its instant ``_ns``.

    ``_counted`` (set only when it is cancelled while pending) says that the loop counts it
    among the cancelled timers still in a bucket; ``when()`` is computed from ``_ns`` when asked.
    """

    __slots__ = ("_counted", "_ns")
    if TYPE_CHECKING:
        _ns: int

    @property
    def _when(self) -> float:
        return self._ns / NS

    def cancel(self) -> None:
        if not self._cancelled:
            loop = self._loop
            if self._ns > loop._now:  # certainly still in its bucket: garbage until it comes up
                loop._cancelled_timers += 1
                self._counted = True
            if loop._debug:
                self._repr = repr(self)
            self._cancelled = True
            self._callback = None
            self._args = None


class NeverTimer(Timer):
    """A timer for an infinite instant: never due, so kept in no bucket."""

    __slots__ = ()
    _when = math.inf

    def cancel(self) -> None:
        if not self._cancelled:
            if self._loop._debug:
                self._repr = repr(self)
            self._cancelled = True
            self._callback = None
            self._args = None


def sweep(buckets: dict[int, list[Timer]], instants: list[int]) -> None:
    """Drop the cancelled timers from ``buckets``, and the instants left with none."""
    for when, bucket in list(buckets.items()):
        bucket[:] = [timer for timer in bucket if not timer._cancelled]
        if not bucket:
            del buckets[when]
    instants[:] = buckets
    heapq.heapify(instants)
