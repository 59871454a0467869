"""``run()``: a coroutine on the virtual clock or on a wall-clock loop that keeps its instants."""

from __future__ import annotations

import asyncio
import functools
import selectors
from collections.abc import Callable, Coroutine
from typing import Any, Literal, TypeVar

from .loop import DEFAULT_HOLD_TIMEOUT, DEFAULT_MAX_IDLE_ITERATIONS, VirtualEventLoop

__all__ = ["WALL_MAX_WAIT", "run", "wall_event_loop"]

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


class _ShortWaitSelector(selectors.DefaultSelector):
    """The default selector, but it waits at most :data:`WALL_MAX_WAIT` while timers pend.

    Linux lets a blocking ``epoll_wait`` overrun its timeout by up to 0.1 % of it (timer
    slack), so asyncio's timers fire about 1 ms late per second waited, and on a long mission
    every later instant is counted from a late one (measured: 40-100 ms behind the virtual
    clock's instants after 40-110 s). Waiting in short slices keeps each overrun to
    microseconds; an idle loop with no timer still blocks for as long as it likes.
    """

    def select(self, timeout: float | None = None) -> list[tuple[selectors.SelectorKey, int]]:
        if timeout is not None and timeout > WALL_MAX_WAIT:
            timeout = WALL_MAX_WAIT
        return super().select(timeout)


def wall_event_loop() -> asyncio.AbstractEventLoop:
    """asyncio's selector event loop on the wall clock, with timers that keep their instants.

    This is what ``run(clock="wall")`` runs on: an ordinary
    :class:`asyncio.SelectorEventLoop` whose selector waits in slices of at most
    :data:`WALL_MAX_WAIT` seconds (see :class:`_ShortWaitSelector`).
    """
    return asyncio.SelectorEventLoop(_ShortWaitSelector())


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
