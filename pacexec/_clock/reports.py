"""The virtual loop's error text: bad settings, deadlock, stalled outside work, livelock, real I/O.

Kept apart from :mod:`.loop` so that the loop reads as its rules; each function here only
formats what the loop hands it.
"""

from __future__ import annotations

import asyncio
import math
from collections.abc import Callable, Iterable
from typing import Any, NoReturn

from .._errors import UnsupportedOnVirtualClock
from .where import describe, thread_at, where

Hold = Any  # outside.Hold, which imports this module

__all__ = ["REAL_IO", "deadlock", "livelock", "refusal", "settings_error", "stalled"]


def settings_error(
    start: float, max_idle_iterations: int, hold_timeout: float | None
) -> Exception | None:
    """What is wrong with a virtual loop's settings, as the exception to raise (None: nothing)."""
    if isinstance(start, bool) or not isinstance(start, int | float):
        return TypeError(f"start must be a number of seconds, got {start!r}")
    if not math.isfinite(start):
        return ValueError(f"start must be finite, got {start!r}")
    if isinstance(max_idle_iterations, bool) or not isinstance(max_idle_iterations, int):
        return TypeError(f"max_idle_iterations must be an int, got {max_idle_iterations!r}")
    if max_idle_iterations < 1:
        return ValueError(f"max_idle_iterations must be at least 1, got {max_idle_iterations}")
    if hold_timeout is not None and not 0.0 < hold_timeout < math.inf:
        return ValueError(f"hold_timeout must be positive and finite or None, got {hold_timeout}")
    return None


def _tasks(tasks: Iterable[asyncio.Task[object]]) -> tuple[int, str]:
    """How many tasks wait, and one line each saying where."""
    ordered = sorted(tasks, key=lambda task: task.get_name())
    return len(ordered), "".join(
        f"\n  task {t.get_name()!r} awaits at {where(t.get_coro())}" for t in ordered
    )


def _holder(hold: Hold) -> str:
    if hold._thread is None:
        return str(hold.what)
    return f"{hold.what}, now at {thread_at(hold._thread)}"


def deadlock(now: float, tasks: Iterable[asyncio.Task[object]], holds: Iterable[Hold]) -> str:
    """Nothing is ready, no timer pends; ``holds`` are jobs blocked waiting for the loop."""
    count, lines = _tasks(tasks)
    blocked = sorted(_holder(hold) for hold in holds)
    if blocked:
        return (
            f"deadlock at t={now} s: outside work waits for this loop, which has nothing left"
            f" to run (no callback is ready, no timer is pending): {'; '.join(blocked)}."
            f" Waiting: {count} task(s){lines}"
        )
    return (
        f"deadlock at t={now} s: no callback is ready, no timer is pending and no outside work"
        f" is outstanding, so nothing can wake the {count} waiting task(s){lines}"
    )


def stalled(
    now: float,
    timeout: float,
    holds: Iterable[Hold],
    tasks: Iterable[asyncio.Task[object]],
    timers: int,
) -> str:
    """Outside work held time for ``timeout`` real seconds without calling back."""
    holders = "; ".join(sorted(_holder(hold) for hold in holds))
    count, lines = _tasks(tasks)
    return (
        f"outside work held time at t={now} s for {timeout:g} s of real time without calling"
        f" back: {holders}. Time stands still while it works; it moves while an executor job"
        " that has handed this loop a callback (call_soon_threadsafe, run_coroutine_threadsafe)"
        " is blocked waiting (a lock, event, queue or future). Work that waits for something"
        " else, or waits for this loop through shared state without handing it a callback,"
        " never ends on a frozen clock: await the result in the loop instead, or give a larger"
        f" hold_timeout. Waiting: {count} task(s), {timers} timer(s){lines}"
    )


def livelock(now: float, idle: int, limit: int, ready: Iterable[asyncio.Handle]) -> str:
    running = "; ".join(describe(handle) for handle in ready)
    return (
        f"livelock at t={now} s: {idle} loop iterations in a row without time advancing, more"
        f" than max_idle_iterations={limit}; expected the tasks to wait for a timer, but"
        f" callbacks keep running at this instant, among them: {running}"
    )


# What needs a selector, a child watcher or a signal: refused on the virtual clock.
REAL_IO = (
    *("add_reader", "remove_reader", "add_writer", "remove_writer"),
    *("add_signal_handler", "remove_signal_handler", "getaddrinfo", "getnameinfo"),
    *("create_connection", "create_server", "create_datagram_endpoint", "start_tls"),
    *("create_unix_connection", "create_unix_server", "connect_accepted_socket", "sendfile"),
    *("connect_read_pipe", "connect_write_pipe", "subprocess_exec", "subprocess_shell"),
    *("sock_accept", "sock_connect", "sock_recv", "sock_recv_into", "sock_recvfrom"),
    *("sock_recvfrom_into", "sock_sendall", "sock_sendfile", "sock_sendto"),
)


def refusal(name: str) -> Callable[..., NoReturn]:
    """The loop's method ``name`` of :data:`REAL_IO`: it raises UnsupportedOnVirtualClock."""

    def refuse(self: object, *args: object, **kwargs: object) -> NoReturn:
        raise UnsupportedOnVirtualClock(
            f"loop.{name}() does real I/O, which the virtual clock cannot wait for (it has no"
            " selector and never sleeps); run this program on the wall clock:"
            " pacexec.run(main, clock='wall')"
        )

    refuse.__name__ = refuse.__qualname__ = name
    return refuse
