"""Where a task or a thread waits: for the loop's error messages, and to see a thread blocked.

:func:`blocked_waiter` is how the virtual loop tells that a thread doing outside work is blocked
(so it does no work that time should stand still for): the thread's innermost frame is
:meth:`threading.Condition.wait`, which is where :class:`threading.Event`, :class:`queue.Queue`,
:class:`threading.Semaphore` and :class:`concurrent.futures.Future` all wait, and its waiter
lock is still locked, so nobody has woken it yet.
"""

from __future__ import annotations

import asyncio
import os
import sys
import threading
from types import FrameType

__all__ = ["blocked_waiter", "describe", "thread_at", "where"]

_CONDITION_WAIT = threading.Condition.wait.__code__
_THREADING = threading.__file__
_CONCURRENT = os.path.join("concurrent", "futures")


def where(coro: object) -> str:
    """Where a chain of coroutines is suspended, outermost first: ``file:line in name``."""
    places = []
    while coro is not None:
        frame = getattr(coro, "cr_frame", None) or getattr(coro, "gi_frame", None)
        if frame is not None:
            places.append(f"{frame.f_code.co_filename}:{frame.f_lineno} in {frame.f_code.co_name}")
        coro = getattr(coro, "cr_await", None) or getattr(coro, "gi_yieldfrom", None)
    return " -> ".join(places) or "(finished)"


def describe(handle: asyncio.Handle) -> str:
    owner = getattr(getattr(handle, "_callback", None), "__self__", None)
    if isinstance(owner, asyncio.Task):
        return f"task {owner.get_name()!r} at {where(owner.get_coro())}"
    return repr(handle)


def blocked_waiter(thread: int) -> object | None:
    """The lock the thread ``thread`` is blocked on in ``Condition.wait``, if nobody woke it.

    None if the thread runs, waits elsewhere (``time.sleep``, I/O, a bare lock: it may be doing
    the work), has been notified but not yet run again, or has ended.
    """
    frame = sys._current_frames().get(thread)
    if frame is None or frame.f_code is not _CONDITION_WAIT:
        return None
    waiter = frame.f_locals.get("waiter")  # Condition.wait's own lock, released by notify()
    locked = getattr(waiter, "locked", None)
    return waiter if callable(locked) and locked() else None


def thread_at(thread: int) -> str:
    """``file:line in name`` of the innermost frame of ``thread`` outside threading's own."""
    frame: FrameType | None = sys._current_frames().get(thread)
    while frame is not None and (
        frame.f_code.co_filename == _THREADING or _CONCURRENT in frame.f_code.co_filename
    ):
        frame = frame.f_back
    if frame is None:
        return "(not running)"
    return f"{frame.f_code.co_filename}:{frame.f_lineno} in {frame.f_code.co_name}"
