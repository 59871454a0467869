"""Where a task waits, for the loop's error messages (deadlock, livelock, a stalled hold)."""

from __future__ import annotations

import asyncio

__all__ = ["describe", "where"]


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
