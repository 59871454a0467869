"""Outside work and the virtual clock: holds, and waiting for the work while time stands still.

Work done in another thread holds time still (:class:`Hold`), because it costs no virtual
time: the loop waits for it in real time. A job in one of the loop's executor threads is also
watched: once it has handed the loop a callback (``call_soon_threadsafe``, which
``asyncio.run_coroutine_threadsafe`` uses), a job blocked on a lock, event, condition, queue or
future that nobody has signalled is waiting *for the loop*, so the loop lets time move
(:func:`wait_for_outside_work`). A blocked job does no work, so the instants the loop gives are
the same every run; it looks at such a job at most every few milliseconds of real time.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import math
import sys
import threading
from collections.abc import Callable
from types import TracebackType
from typing import Any, TypeVar, TypeVarTuple

from .._errors import DeadlockError
from . import reports
from .where import blocked_waiter

# The loop is typed Any here: it imports this module, which may not import it back.
VirtualEventLoop = Any

__all__ = ["Hold", "OutsideWork", "caller", "run_held", "wait_for_outside_work"]

T = TypeVar("T")
_Ts = TypeVarTuple("_Ts")

# Real seconds between looks at jobs that may block waiting for the loop: first, at most.
_FIRST_LOOK, _LAST_LOOK = 0.0001, 0.005


class OutsideWork:
    """A loop's outside work: its holds, the executor threads running them, and how to wake it.

    One object, not five attributes of the loop: an instance with more than 30 attributes
    loses CPython's fast attribute access, and the loop reads its own on every callback.
    """

    __slots__ = ("holders", "holds", "lock", "timeout", "wakeup")

    def __init__(self, timeout: float | None) -> None:
        self.holds: set[Hold] = set()  # outstanding
        self.holders: dict[int, Hold] = {}  # executor thread -> the hold of the job it runs
        self.lock = threading.Lock()
        self.timeout = timeout  # hold_timeout
        self.wakeup = threading.Event()  # set by call_soon_threadsafe and Hold.release


class Hold:
    """Outside work the virtual clock waits for; :meth:`release` it once it has called back.

    Make it in the loop's thread before the work starts (:meth:`VirtualEventLoop.hold` or
    :func:`hold`); use it as a context manager around the ``await`` of the work's result, or
    call :meth:`release` (from any thread, as often as you like). A hold on a loop that is not
    virtual (``loop=None``) does nothing. ``what`` names the work in a DeadlockError (default:
    the line that made the hold).
    """

    __slots__ = ("_asked", "_loop", "_released", "_thread", "what")

    def __init__(self, loop: VirtualEventLoop | None, what: str | None = None) -> None:
        self._loop = loop
        self._released = loop is None
        self._thread: int | None = None  # the thread doing the work, while an executor runs it
        self._asked = False  # that thread has handed the loop a callback
        self.what = what or ("" if loop is None else f"a hold made at {caller()}")
        if loop is not None:
            with loop._outside.lock:
                loop._outside.holds.add(self)

    def release(self, _future: object = None) -> None:
        """Let time move again once no other hold is left; also usable as a done callback."""
        loop = self._loop
        if loop is None:
            return
        outside = loop._outside
        with outside.lock:
            if self._released:
                return
            self._released = True
            outside.holds.discard(self)
        outside.wakeup.set()

    def waits_for_loop(self) -> bool:
        """Its thread has handed the loop a callback and is blocked where nobody woke it."""
        thread = self._thread
        return self._asked and thread is not None and blocked_waiter(thread) is not None

    def run(self, func: Callable[[*_Ts], T], *args: *_Ts) -> T:
        """``func(*args)`` in an executor's thread, known to the loop as this hold's thread."""
        assert self._loop is not None
        holders = self._loop._outside.holders
        self._thread = thread = threading.get_ident()
        holders[thread] = self
        try:
            return func(*args)
        finally:
            del holders[thread]
            self._thread = None

    def __enter__(self) -> Hold:
        return self

    def __exit__(
        self, _t: type[BaseException] | None, _e: BaseException | None, _tb: TracebackType | None
    ) -> None:
        self.release()


def wait_for_outside_work(loop: VirtualEventLoop) -> bool:
    """Nothing is ready and work holds time: wait for it in real time.

    Returns False once something is ready (the work called back), True once time may move (no
    hold is left, or every holder is blocked waiting for the loop). Raises DeadlockError when
    the work makes no call back for ``hold_timeout`` real seconds.
    """
    outside = loop._outside
    limit = math.inf if outside.timeout is None else outside.timeout
    quiet = 0.0  # real seconds waited without a call back: the sum of the waits that timed out
    look = _FIRST_LOOK
    while outside.holds and not loop._ready:
        holds = list(outside.holds)
        if all(hold.waits_for_loop() for hold in holds):
            return True
        # A job that handed the loop a callback may block for the answer at any moment: look
        # again soon. Other work calls back or is released, either of which sets wakeup.
        timeout = min(look if any(hold._asked for hold in holds) else math.inf, limit - quiet)
        if outside.wakeup.wait(None if timeout == math.inf else timeout):
            outside.wakeup.clear()
            quiet, look = 0.0, _FIRST_LOOK
            continue
        quiet += timeout
        look = min(2 * look, _LAST_LOOK)
        if quiet >= limit:
            raise DeadlockError(
                reports.stalled(
                    loop.time(), limit, holds, asyncio.all_tasks(loop), loop._pending_timers()
                )
            )
    return not loop._ready


def run_held(
    loop: VirtualEventLoop,
    submit: Callable[..., asyncio.Future[T]],
    executor: object,
    func: Callable[[*_Ts], T],
    *args: *_Ts,
) -> asyncio.Future[T]:
    """``submit(executor, func, *args)`` (``BaseEventLoop.run_in_executor``) under a hold.

    In a thread pool the job runs through :meth:`Hold.run`, so that the loop can see it wait;
    other executors may pickle what they run (a process pool) and get ``func`` as it is.
    """
    name = getattr(func, "__qualname__", None) or type(func).__name__
    token = Hold(loop, f"the executor job {name}() started at {caller()}")
    try:
        if executor is None or isinstance(executor, concurrent.futures.ThreadPoolExecutor):
            future = submit(executor, token.run, func, *args)
        else:
            future = submit(executor, func, *args)
    except BaseException:
        token.release()
        raise
    future.add_done_callback(token.release)
    return future


def caller() -> str:
    """``file:line`` of the nearest caller outside pacexec's clock and asyncio."""
    frame = sys._getframe(1)
    here = __file__.rpartition("outside.py")[0]
    while frame.f_back is not None and (
        frame.f_code.co_filename.startswith(here) or "asyncio" in frame.f_code.co_filename
    ):
        frame = frame.f_back
    return f"{frame.f_code.co_filename}:{frame.f_lineno}"
