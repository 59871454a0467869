"""The virtual-time asyncio event loop (``run()`` is in :mod:`.run`, error text in :mod:`.reports`).

:class:`VirtualEventLoop` is an ordinary :class:`asyncio.AbstractEventLoop` whose clock is a
number, not a wall clock: a mission of minutes runs in milliseconds, the same way every time.
Its rules (``tests/clock/test_clock.py`` states each one as tests):

Autojump
    Whenever no callback is ready, time jumps at once to the earliest pending timer. The loop
    never sleeps and never spins. Time starts at ``start`` (0.0 unless given; finite).
Exact time
    Time is kept as an integer number of nanoseconds (``time_ns()``); the resolution is
    **1 ns**. ``call_later(delay)`` (so ``asyncio.sleep``) rounds the *delay* to the nearest
    nanosecond and adds it to the integer clock, so 100,000 sleeps of 0.01 s end at exactly
    1000.0. ``call_at(when)`` rounds ``when - time()`` the same way, so ``loop.time() + d``
    lands on ``time_ns() + round(d * 1e9)`` wherever the float allows it; a float carries about
    0.24 µs near 1.7e9 s, so prefer delays to absolute times when starting near the epoch.
    ``time()`` is ``time_ns() / 1e9``, correctly rounded. A deadline in the past counts as
    now; an infinite one never comes (a task sleeping for ever waits, see deadlock).
Order
    Callbacks run in the order they were scheduled (``call_soon`` is FIFO). Each iteration
    first appends the timers that are due to the ready queue, in (deadline, scheduling order),
    then runs exactly the callbacks that were ready when it began; callbacks they schedule run
    in the next iteration. Timers due at the same instant therefore run in the order they were
    scheduled. Same program, same order, every run.
Deadlock
    If nothing is ready, no timer is pending and no outside work is outstanding, nothing can
    ever wake the waiting tasks: the loop raises :class:`~pacexec.DeadlockError` at once (out
    of ``run_until_complete``/``run``), naming each task and the lines where it awaits.
Outside work
    Work in another thread that will call back with ``call_soon_threadsafe`` is registered
    with :meth:`VirtualEventLoop.hold` (or :func:`hold`); ``run_in_executor`` and so
    ``asyncio.to_thread`` do it for you. While it works time stands still (the loop blocks in
    real time, without spinning, until it calls back), so it costs **no virtual time**; charge
    it with :func:`charge` or :func:`compute`. An executor job that has handed the loop a
    callback (``call_soon_threadsafe``, so ``run_coroutine_threadsafe``) and then blocks on a
    lock, event, queue or future that nobody has signalled waits *for the loop*: time moves
    meanwhile (:mod:`.outside`); with nothing left to run, DeadlockError names the job. Work
    that holds time without calling back for ``hold_timeout`` real seconds
    (:data:`DEFAULT_HOLD_TIMEOUT`; None: no limit) raises DeadlockError naming each hold.
Livelock
    More than ``max_idle_iterations`` loop iterations in a row without time advancing (tasks
    that only ``sleep(0)`` while waiting for time to pass) raise :class:`~pacexec.LivelockError`.
Real I/O
    Sockets, pipes, subprocesses, DNS and signal handlers raise
    :class:`~pacexec.UnsupportedOnVirtualClock`: run such programs with ``clock="wall"``.

Everything else in asyncio works unchanged (tasks, ``sleep``, ``wait_for``, ``timeout``,
``TaskGroup``, ``gather``, ``shield``, queues, locks, async generators, executors), because the
loop is a :class:`asyncio.BaseEventLoop` that replaces only the clock, the timers and the
iteration (``_run_once`` is still one iteration; ``run_forever`` runs them inline).
"""

from __future__ import annotations

import asyncio
import collections
import contextvars
import heapq
import sys
import threading
from asyncio import format_helpers, futures
from asyncio.format_helpers import extract_stack
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, TypeVar, TypeVarTuple

from .._errors import DeadlockError, LivelockError
from . import reports
from .handles import NS, NeverTimer, ReadyHandle, Timer, seconds_to_ns, sweep
from .outside import Hold, OutsideWork, run_held, wait_for_outside_work

__all__ = [
    "DEFAULT_HOLD_TIMEOUT",
    "DEFAULT_MAX_IDLE_ITERATIONS",
    "Hold",
    "VirtualEventLoop",
    "hold",
    "is_virtual",
]

T = TypeVar("T")
_Ts = TypeVarTuple("_Ts")

DEFAULT_MAX_IDLE_ITERATIONS = 1_000_000
"""Loop iterations in a row at one instant before :class:`~pacexec.LivelockError`."""

DEFAULT_HOLD_TIMEOUT = 60.0
"""Real seconds outside work may hold time without a call back before a DeadlockError."""

# asyncio.sleep's timer callback, run without a context of its own: it only sets a future,
# whose callbacks keep theirs.
_SET_RESULT = futures._set_result_unless_cancelled  # type: ignore[attr-defined]
_NO_CONTEXT = contextvars.Context()
_COMPACT_ABOVE = 100  # cancelled timers in buckets before the loop considers sweeping them


class VirtualEventLoop(asyncio.BaseEventLoop):
    """An asyncio event loop on a virtual clock; the module docstring gives its rules.

    Use it through :func:`run`, ``asyncio.Runner(loop_factory=VirtualEventLoop)`` or directly
    (``loop.run_until_complete(...)``, then ``loop.close()``). ``start`` is the first instant in
    seconds; ``max_idle_iterations`` is the livelock limit; ``hold_timeout`` the real seconds
    outside work may hold time without calling back (None: for ever).
    """

    if TYPE_CHECKING:  # BaseEventLoop's private state, which typeshed leaves out
        _closed: bool
        _debug: bool
        _stopping: bool
        _ready: collections.deque[ReadyHandle]

        def _check_thread(self) -> None: ...
        def _check_callback(self, callback: object, method: str) -> None: ...

    def __init__(
        self,
        start: float = 0.0,
        *,
        max_idle_iterations: int = DEFAULT_MAX_IDLE_ITERATIONS,
        hold_timeout: float | None = DEFAULT_HOLD_TIMEOUT,
    ) -> None:
        super().__init__()
        error = reports.settings_error(start, max_idle_iterations, hold_timeout)
        if error is not None:
            asyncio.BaseEventLoop.close(self)  # closed, so that no __del__ warns of it
            raise error
        self._now = seconds_to_ns(start)
        self._instants: list[int] = []  # a heap of the instants that have a bucket
        self._buckets: dict[int, list[Timer]] = {}  # instant -> its timers, in order
        self._cancelled_timers = 0  # cancelled timers still in a bucket
        self._compact_above = _COMPACT_ABOVE
        self._max_idle = max_idle_iterations
        self._inline = False  # run_forever is running: _run_once iterates until stop()
        self._outside = OutsideWork(hold_timeout)

    # -- the clock -----------------------------------------------------------------------------

    def time(self) -> float:
        """Virtual time in seconds: ``time_ns() / 1e9``, correctly rounded."""
        return self._now / NS

    def time_ns(self) -> int:
        """Virtual time in integer nanoseconds."""
        return self._now

    def advance_time(self, seconds: float) -> None:
        """Move the clock ``seconds`` ahead at once (as CPython's test loop can); timers that
        come due meanwhile run in the next iteration, in order, at the new time."""
        step = (seconds * 1e9).__round__()
        if step > 0:
            self._now += step

    def call_later(
        self,
        delay: float,
        callback: Callable[[*_Ts], object],
        *args: *_Ts,
        context: contextvars.Context | None = None,
    ) -> asyncio.TimerHandle:
        if self._closed:
            raise RuntimeError("Event loop is closed")
        if self._debug:
            self._debug_checks(callback, "call_later")
        try:
            step = (delay * 1e9).__round__()  # round(), without looking the method up by name
        except OverflowError:  # infinite, or beyond any instant the clock can reach
            if delay > 0:  # never due: kept out of the buckets, so a task sleeping for ever waits
                return self._fill(NeverTimer(), callback, args, context)
            step = 0
        when = self._now + step if step > 0 else self._now
        timer: Timer = Timer()  # ReadyHandle's fields, set here rather than in a call: the hot path
        timer._callback = callback
        timer._args = args
        timer._loop = self
        if context is None:  # asyncio.sleep's timer needs none, see _run_once
            context = _NO_CONTEXT if callback is _SET_RESULT else contextvars.copy_context()
        timer._context = context
        timer._cancelled = False
        timer._repr = None
        timer._source_traceback = extract_stack(sys._getframe(1)) if self._debug else None
        timer._ns = when
        bucket = self._buckets.get(when)
        if bucket is None:
            self._buckets[when] = [timer]
            heapq.heappush(self._instants, when)
        else:
            bucket.append(timer)
        return timer

    def call_at(
        self,
        when: float,
        callback: Callable[[*_Ts], object],
        *args: *_Ts,
        context: contextvars.Context | None = None,
    ) -> asyncio.TimerHandle:
        return self.call_later(when - self._now / NS, callback, *args, context=context)

    def call_soon(
        self,
        callback: Callable[[*_Ts], object],
        *args: *_Ts,
        context: contextvars.Context | None = None,
    ) -> asyncio.Handle:
        if self._closed:
            raise RuntimeError("Event loop is closed")
        if self._debug:
            self._debug_checks(callback, "call_soon")
        handle: ReadyHandle = ReadyHandle()  # as in call_later
        handle._callback = callback
        handle._args = args
        handle._loop = self
        handle._context = contextvars.copy_context() if context is None else context
        handle._cancelled = False
        handle._repr = None
        handle._source_traceback = extract_stack(sys._getframe(1)) if self._debug else None
        self._ready.append(handle)
        return handle

    def _fill(self, handle: NeverTimer, callback: Any, args: Any, context: Any) -> NeverTimer:
        """A bare handle's fields, off the hot path; the caller's caller is its source."""
        handle._callback = callback
        handle._args = args
        handle._loop = self
        handle._context = contextvars.copy_context() if context is None else context
        handle._cancelled = False
        handle._repr = None
        handle._source_traceback = extract_stack(sys._getframe(2)) if self._debug else None
        return handle

    def _debug_checks(self, callback: object, method: str) -> None:
        self._check_thread()
        self._check_callback(callback, method)

    def call_soon_threadsafe(
        self,
        callback: Callable[[*_Ts], object],
        *args: *_Ts,
        context: contextvars.Context | None = None,
    ) -> asyncio.Handle:
        holder = self._outside.holders.get(threading.get_ident())
        if holder is not None:  # an executor job hands the loop work: it may wait for it
            holder._asked = True
        return super().call_soon_threadsafe(callback, *args, context=context)

    # -- the iteration -------------------------------------------------------------------------

    def run_forever(self) -> None:
        self._inline = True  # BaseEventLoop.run_forever calls _run_once once: it runs them all
        try:
            super().run_forever()
        finally:
            self._inline = False

    def _run_once(self) -> None:
        """One iteration; under ``run_forever``, iterations until ``stop()``, inlined for speed.

        An iteration appends the due timers to the ready callbacks; if none is ready, waits for
        outside work or jumps to the next timer (or raises); then runs the callbacks that were
        ready, in order.
        """
        ready, instants, buckets, outside = (
            self._ready,
            self._instants,
            self._buckets,
            self._outside,
        )
        popleft = ready.popleft
        inline, limit = self._inline, self._max_idle
        idle = 0  # iterations since time last moved
        while True:
            idle += 1
            if instants and instants[0] <= self._now:
                self._pop_due()
            if not ready and not self._stopping:
                if (  # the usual jump, inline: to a bucket whose first timer is live
                    instants
                    and not outside.holds
                    and not buckets[instants[0]][0]._cancelled
                    and self._cancelled_timers <= self._compact_above
                ):
                    when = heapq.heappop(instants)
                    ready.extend(buckets.pop(when))
                    self._now = when
                    idle = 0
                elif self._advance():
                    idle = 0
            if idle > limit:
                raise LivelockError(reports.livelock(self.time(), idle, limit, list(ready)[:3]))
            for _ in range(len(ready)):
                handle = popleft()
                if handle._cancelled:
                    if getattr(handle, "_counted", False):  # it leaves its bucket
                        self._cancelled_timers -= 1
                    continue
                try:  # Handle._run, inlined
                    callback, args = handle._callback, handle._args
                    if callback is _SET_RESULT:  # as the function does, asking less often
                        future, result = args
                        try:
                            future.set_result(result)
                        except asyncio.InvalidStateError:
                            if not future.cancelled():
                                raise
                    elif len(args) == 1:  # a task's or future's callback: no list, no tuple
                        handle._context.run(callback, args[0])
                    else:
                        handle._context.run(callback, *args)
                except (SystemExit, KeyboardInterrupt):
                    raise
                except BaseException as exc:
                    self._callback_failed(handle, exc)
            handle = None  # type: ignore[assignment]  # no cycle through a raised exception
            if self._stopping or not inline:
                return

    def _pop_due(self) -> None:
        instants, buckets, ready, now = self._instants, self._buckets, self._ready, self._now
        while instants and instants[0] <= now:
            ready.extend(buckets.pop(heapq.heappop(instants)))

    def _advance(self) -> bool:
        """Nothing ready: wait for outside work (False: it called back), jump (True) or raise."""
        if self._outside.holds and not wait_for_outside_work(self):
            return False
        if self._cancelled_timers > self._compact_above:
            self._compact()
        instants, buckets = self._instants, self._buckets
        while instants:  # every instant is in the future: the due ones were popped
            when = heapq.heappop(instants)
            bucket = buckets.pop(when)
            for timer in bucket:
                if not timer._cancelled:
                    self._now = when
                    self._ready.extend(bucket)  # its cancelled timers are skipped as they come
                    return True
            self._cancelled_timers -= sum(getattr(timer, "_counted", False) for timer in bucket)
        waiting = [hold for hold in list(self._outside.holds) if hold.waits_for_loop()]
        raise DeadlockError(reports.deadlock(self.time(), asyncio.all_tasks(self), waiting))

    def _compact(self) -> None:
        """Sweep the cancelled timers out of the buckets if they are most of them."""
        if 2 * self._cancelled_timers <= self._pending_timers() + self._cancelled_timers:
            self._compact_above = 2 * self._cancelled_timers  # look again when twice as many
            return
        sweep(self._buckets, self._instants)
        self._cancelled_timers = 0
        self._compact_above = _COMPACT_ABOVE

    def _pending_timers(self) -> int:
        """Timers waiting in buckets that are not cancelled."""
        return sum(map(len, self._buckets.values())) - self._cancelled_timers

    def _callback_failed(self, handle: ReadyHandle, exc: BaseException) -> None:
        source = format_helpers._format_callback_source(handle._callback, handle._args)
        context = {"message": f"Exception in callback {source}", "exception": exc, "handle": handle}
        if handle._source_traceback:
            context["source_traceback"] = handle._source_traceback
        self.call_exception_handler(context)

    def _write_to_self(self) -> None:
        self._outside.wakeup.set()

    # -- outside work --------------------------------------------------------------------------

    def hold(self, what: str | None = None) -> Hold:
        """Register outside work: time stands still until the returned hold is released."""
        return Hold(self, what)

    def run_in_executor(
        self, executor: Any, func: Callable[[*_Ts], T], *args: *_Ts
    ) -> asyncio.Future[T]:
        """``BaseEventLoop.run_in_executor``, holding time still while the job works."""
        if self._debug:
            self._check_callback(func, "run_in_executor")
        return run_held(self, super().run_in_executor, executor, func, *args)

    async def shutdown_default_executor(self, *args: Any, **kwargs: Any) -> None:
        with self.hold("shutdown_default_executor()"):  # its thread calls back threadsafe
            await super().shutdown_default_executor(*args, **kwargs)

    def close(self) -> None:
        super().close()
        self._buckets.clear()
        self._instants.clear()


for _name in reports.REAL_IO:
    setattr(VirtualEventLoop, _name, reports.refusal(_name))


def hold(loop: asyncio.AbstractEventLoop | None = None) -> Hold:
    """Register outside work with ``loop`` (default: the running loop); no-op on the wall clock."""
    loop = asyncio.get_running_loop() if loop is None else loop
    return loop.hold() if isinstance(loop, VirtualEventLoop) else Hold(None)


def is_virtual(loop: asyncio.AbstractEventLoop | None = None) -> bool:
    """Whether ``loop`` (default: the running loop) is a :class:`VirtualEventLoop`."""
    return isinstance(asyncio.get_running_loop() if loop is None else loop, VirtualEventLoop)
