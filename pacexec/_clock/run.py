"""``run()``: a coroutine on the virtual clock, or on the wall clock's loop (:mod:`.wall`)."""

from __future__ import annotations

import asyncio
import functools
import inspect
from collections.abc import Callable, Coroutine
from typing import Any, Literal, TypeVar

from . import reports
from .loop import DEFAULT_HOLD_TIMEOUT, DEFAULT_MAX_IDLE_ITERATIONS, VirtualEventLoop
from .wall import wall_event_loop

__all__ = ["run"]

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
        error = reports.settings_error(start, max_idle_iterations, hold_timeout)
        if error is not None:
            _discard(main)
            raise error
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
    try:
        with asyncio.Runner(debug=debug, loop_factory=factory) as runner:
            return runner.run(main)
    except BaseException:
        if inspect.iscoroutine(main) and inspect.getcoroutinestate(main) == inspect.CORO_CREATED:
            main.close()  # the loop never started it (its factory failed): it warns of nothing
        raise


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
