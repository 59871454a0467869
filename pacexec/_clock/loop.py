"""The virtual-time asyncio event loop (``run`` is in :mod:`.run`, charging in :mod:`.compute`).

:class:`VirtualEventLoop` is an ordinary :class:`asyncio.AbstractEventLoop` whose clock is a
number, not a wall clock: a mission of minutes runs in milliseconds, the same way every time.
Its rules (``tests/test_clock.py`` states each one as tests):

Autojump
    Whenever no callback is ready, time jumps at once to the earliest pending timer. The loop
    never sleeps and never spins. Time starts at ``start`` (0.0 unless given).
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
    Work done outside the loop (another thread) that will call back with
    ``call_soon_threadsafe`` is registered with :meth:`VirtualEventLoop.hold` (or :func:`hold`);
    ``run_in_executor`` and so ``asyncio.to_thread`` do it for you. While such work is
    outstanding time stands still: when nothing is ready the loop blocks in real time (on a
    :class:`threading.Event`, no spinning) until it calls back or is released. Outside work
    therefore costs **no virtual time**; charge it with :func:`charge` or :func:`compute`.
    Work that holds time and itself waits for the loop (a job that calls
    ``asyncio.run_coroutine_threadsafe(coro, loop).result()`` for a coroutine that sleeps)
    would wait for ever: when outside work makes no call back for ``hold_timeout`` seconds of
    real time (:data:`DEFAULT_HOLD_TIMEOUT`; None: no limit) the loop raises
    :class:`~pacexec.DeadlockError` naming each hold, where it was made, and the waiting tasks.
Livelock
    More than ``max_idle_iterations`` loop iterations in a row without time advancing (tasks
    that only ``sleep(0)`` while waiting for time to pass) raise :class:`~pacexec.LivelockError`.
Real I/O
    Sockets, pipes, subprocesses, DNS and signal handlers raise
    :class:`~pacexec.UnsupportedOnVirtualClock`: run such programs with ``clock="wall"``.

Everything else in asyncio works unchanged (tasks, ``sleep``, ``wait_for``, ``timeout``,
``TaskGroup``, ``gather``, ``shield``, queues, locks, async generators, executors), because the
loop is a :class:`asyncio.BaseEventLoop` that replaces only the clock, the timer heap and the
iteration.
"""

from __future__ import annotations

import asyncio
import collections
import contextvars
import heapq
import itertools
import math
import sys
import threading
from asyncio import format_helpers
from asyncio.format_helpers import extract_stack
from collections.abc import Callable
from types import TracebackType
from typing import TYPE_CHECKING, Any, NoReturn, TypeVar, TypeVarTuple

from .._errors import DeadlockError, LivelockError, UnsupportedOnVirtualClock
from .where import describe, where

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

_NS = 1_000_000_000
# What needs a selector, a child watcher or a signal: refused on the virtual clock.
_REAL_IO = (
    *("add_reader", "remove_reader", "add_writer", "remove_writer"),
    *("add_signal_handler", "remove_signal_handler", "getaddrinfo", "getnameinfo"),
    *("create_connection", "create_server", "create_datagram_endpoint", "start_tls"),
    *("create_unix_connection", "create_unix_server", "connect_accepted_socket", "sendfile"),
    *("connect_read_pipe", "connect_write_pipe", "subprocess_exec", "subprocess_shell"),
    *("sock_accept", "sock_connect", "sock_recv", "sock_recv_into", "sock_recvfrom"),
    *("sock_recvfrom_into", "sock_sendall", "sock_sendfile", "sock_sendto"),
)


def _seconds_to_ns(seconds: float) -> int:
    """Seconds to integer nanoseconds, exact for any float (whole and fraction apart)."""
    whole = int(seconds)
    return whole * _NS + round((seconds - whole) * _NS)


class Hold:
    """Outside work the virtual clock waits for; :meth:`release` it once it has called back.

    Make it in the loop's thread before the work starts (:meth:`VirtualEventLoop.hold` or
    :func:`hold`); use it as a context manager around the ``await`` of the work's result, or
    call :meth:`release` (from any thread, as often as you like). A hold on a loop that is not
    virtual (``loop=None``) does nothing. ``what`` names the work in a DeadlockError (default:
    the line that made the hold).
    """

    __slots__ = ("_loop", "_released", "what")

    def __init__(self, loop: VirtualEventLoop | None, what: str | None = None) -> None:
        self._loop = loop
        self._released = loop is None
        self.what = what or ("" if loop is None else f"a hold made at {_caller()}")
        if loop is not None:
            with loop._hold_lock:
                loop._holds.add(self)

    def release(self, _future: object = None) -> None:
        """Let time move again once no other hold is left; also usable as a done callback."""
        loop = self._loop
        if loop is None:
            return
        with loop._hold_lock:
            if self._released:
                return
            self._released = True
            loop._holds.discard(self)
        loop._wakeup.set()

    def __enter__(self) -> Hold:
        return self

    def __exit__(
        self, _t: type[BaseException] | None, _e: BaseException | None, _tb: TracebackType | None
    ) -> None:
        self.release()


class _Handle(asyncio.Handle):
    """``asyncio.Handle`` made without asking ``loop.get_debug()``: the hot path."""

    __slots__ = ()
    if TYPE_CHECKING:
        _callback: Any
        _args: Any
        _context: contextvars.Context
        _loop: VirtualEventLoop
        _source_traceback: Any
        _repr: str | None

    def __init__(self, callback: Any, args: Any, loop: VirtualEventLoop, context: Any) -> None:
        self._callback = callback
        self._args = args
        self._loop = loop
        self._context = contextvars.copy_context() if context is None else context
        self._cancelled = False
        self._repr = None
        self._source_traceback = extract_stack(sys._getframe(2)) if loop._debug else None


class _Timer(_Handle, asyncio.TimerHandle):
    """``asyncio.TimerHandle`` likewise, whose ``cancel`` tells the loop in one call."""

    __slots__ = ()
    if TYPE_CHECKING:
        _scheduled: bool  # in the heap
        _when: float

    def __init__(
        self, when: float, callback: Any, args: Any, loop: VirtualEventLoop, context: Any
    ) -> None:
        # _Handle.__init__'s lines, not a call to it, which would cost a tenth of the speed.
        self._callback = callback
        self._args = args
        self._loop = loop
        self._context = contextvars.copy_context() if context is None else context
        self._cancelled = False
        self._repr = None
        self._source_traceback = extract_stack(sys._getframe(2)) if loop._debug else None
        self._when = when
        self._scheduled = False

    def cancel(self) -> None:
        if not self._cancelled:
            if self._scheduled:  # still in the heap: skipped when it comes up
                self._loop._cancelled_timers += 1
            if self._loop._debug:
                self._repr = repr(self)
            self._cancelled = True
            self._callback = None
            self._args = None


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
        _ready: collections.deque[_Handle]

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
        self._now = _seconds_to_ns(start)
        self._timers: list[tuple[int, int, _Timer]] = []  # a heap of (when_ns, seq, timer)
        self._seq = itertools.count()
        self._cancelled_timers = 0  # cancelled timers still in the heap
        self._max_idle = max_idle_iterations
        self._idle = 0  # iterations since time last moved
        self._holds: set[Hold] = set()  # outside work outstanding
        self._hold_lock = threading.Lock()
        self._hold_timeout = hold_timeout
        self._wakeup = threading.Event()  # set by call_soon_threadsafe and Hold.release
        if max_idle_iterations < 1:
            self.close()
            raise ValueError(f"max_idle_iterations must be at least 1, got {max_idle_iterations}")
        if hold_timeout is not None and not 0.0 < hold_timeout < math.inf:
            self.close()
            raise ValueError(
                f"hold_timeout must be positive and finite or None, got {hold_timeout}"
            )

    # -- the clock -----------------------------------------------------------------------------

    def time(self) -> float:
        """Virtual time in seconds: ``time_ns() / 1e9``, correctly rounded."""
        return self._now / _NS

    def time_ns(self) -> int:
        """Virtual time in integer nanoseconds."""
        return self._now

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
            step = round(delay * 1e9)
        except OverflowError:  # infinite, or beyond any instant the clock can reach
            if delay > 0:  # never due: kept out of the heap, so a task sleeping for ever waits
                return _Timer(math.inf, callback, args, self, context)
            step = 0
        when = self._now + step if step > 0 else self._now
        timer = _Timer(when / _NS, callback, args, self, context)
        timer._scheduled = True
        heapq.heappush(self._timers, (when, next(self._seq), timer))
        return timer

    def call_at(
        self,
        when: float,
        callback: Callable[[*_Ts], object],
        *args: *_Ts,
        context: contextvars.Context | None = None,
    ) -> asyncio.TimerHandle:
        return self.call_later(when - self._now / _NS, callback, *args, context=context)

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
        handle = _Handle(callback, args, self, context)
        self._ready.append(handle)
        return handle

    def _debug_checks(self, callback: object, method: str) -> None:
        self._check_thread()
        self._check_callback(callback, method)

    def _call_soon(self, callback: Any, args: Any, context: Any) -> asyncio.Handle:
        handle = _Handle(callback, args, self, context)  # for call_soon_threadsafe
        self._ready.append(handle)
        return handle

    # -- the iteration -------------------------------------------------------------------------

    def _run_once(self) -> None:
        """Run iterations until ``stop()``: ``run_forever``'s own loop, inlined for speed.

        An iteration appends the due timers to the ready callbacks; if none is ready, waits for
        outside work or jumps to the next timer (or raises); then runs the callbacks that were
        ready, in order.
        """
        ready = self._ready
        timers = self._timers
        popleft = ready.popleft
        self._idle = 0
        while True:
            self._idle += 1
            if timers and timers[0][0] <= self._now:
                self._pop_due()
            if not ready and not self._stopping:
                self._advance()  # a jump sets _idle to 0
            if self._idle > self._max_idle:
                raise LivelockError(self._livelock_report())
            for _ in range(len(ready)):
                handle = popleft()
                if handle._cancelled:
                    continue
                try:  # Handle._run, inlined
                    handle._context.run(handle._callback, *handle._args)
                except (SystemExit, KeyboardInterrupt):
                    raise
                except BaseException as exc:
                    self._callback_failed(handle, exc)
            handle = None  # type: ignore[assignment]  # no cycle through a raised exception
            if self._stopping:
                return

    def _pop_due(self) -> None:
        timers, ready, now = self._timers, self._ready, self._now
        while timers and timers[0][0] <= now:
            timer = heapq.heappop(timers)[2]
            timer._scheduled = False
            if timer._cancelled:
                self._cancelled_timers -= 1
            else:
                ready.append(timer)

    def _advance(self) -> None:
        """Nothing is ready: wait for outside work, else jump to the next timer, else raise."""
        while self._holds and not self._ready:
            if not self._wakeup.wait(self._hold_timeout):
                raise DeadlockError(self._stalled_report())
            self._wakeup.clear()
        if self._ready:
            return
        timers = self._timers
        if self._cancelled_timers > 100 and 2 * self._cancelled_timers > len(timers):
            timers[:] = [entry for entry in timers if not entry[2]._cancelled]
            heapq.heapify(timers)
            self._cancelled_timers = 0
        while timers and timers[0][2]._cancelled:
            heapq.heappop(timers)[2]._scheduled = False
            self._cancelled_timers -= 1
        if not timers:
            raise DeadlockError(self._deadlock_report())
        self._now = timers[0][0]
        self._idle = 0
        self._pop_due()

    def _callback_failed(self, handle: _Handle, exc: BaseException) -> None:
        source = format_helpers._format_callback_source(handle._callback, handle._args)
        context = {"message": f"Exception in callback {source}", "exception": exc, "handle": handle}
        if handle._source_traceback:
            context["source_traceback"] = handle._source_traceback
        self.call_exception_handler(context)

    def _write_to_self(self) -> None:
        self._wakeup.set()

    # -- outside work --------------------------------------------------------------------------

    def hold(self, what: str | None = None) -> Hold:
        """Register outside work: time stands still until the returned hold is released."""
        return Hold(self, what)

    def run_in_executor(
        self, executor: Any, func: Callable[[*_Ts], T], *args: *_Ts
    ) -> asyncio.Future[T]:
        """``BaseEventLoop.run_in_executor``, holding time still until the job is done."""
        name = getattr(func, "__qualname__", None) or type(func).__name__
        what = f"the executor job {name}() started at {_caller()}"
        future = super().run_in_executor(executor, func, *args)
        future.add_done_callback(self.hold(what).release)
        return future

    async def shutdown_default_executor(self, *args: Any, **kwargs: Any) -> None:
        with self.hold("shutdown_default_executor()"):  # its thread calls back threadsafe
            await super().shutdown_default_executor(*args, **kwargs)

    def close(self) -> None:
        super().close()
        self._timers.clear()

    # -- reports -------------------------------------------------------------------------------

    def _waiting(self) -> tuple[int, str]:
        """How many tasks wait, and one line each saying where."""
        tasks = sorted(asyncio.all_tasks(self), key=lambda task: task.get_name())
        return len(tasks), "".join(
            f"\n  task {t.get_name()!r} awaits at {where(t.get_coro())}" for t in tasks
        )

    def _deadlock_report(self) -> str:
        count, lines = self._waiting()
        return (
            f"deadlock at t={self.time()} s: no callback is ready, no timer is pending and no"
            f" outside work is outstanding, so nothing can wake the {count} waiting"
            f" task(s){lines}"
        )

    def _stalled_report(self) -> str:
        holders = "; ".join(sorted(hold.what for hold in list(self._holds)))
        count, lines = self._waiting()
        return (
            f"outside work held time at t={self.time()} s for {self._hold_timeout:g} s of real"
            f" time without calling back: {holders}. If it waits for this loop (e.g."
            " run_coroutine_threadsafe(coro, loop).result() for a coroutine that sleeps), it"
            " never ends: time cannot advance while it holds; await the coroutine in the loop"
            f" instead, or give a larger hold_timeout. Waiting: {count} task(s), "
            f"{len(self._timers) - self._cancelled_timers} timer(s){lines}"
        )

    def _livelock_report(self) -> str:
        running = "; ".join(describe(handle) for handle in itertools.islice(self._ready, 3))
        return (
            f"livelock at t={self.time()} s: {self._idle} loop iterations in a row without time"
            f" advancing, more than max_idle_iterations={self._max_idle}; expected the tasks to"
            f" wait for a timer, but callbacks keep running at this instant, among them: {running}"
        )


def _caller() -> str:
    """``file:line`` of the nearest caller outside this module and asyncio."""
    frame = sys._getframe(1)
    while frame.f_back is not None and (
        frame.f_code.co_filename == __file__ or "asyncio" in frame.f_code.co_filename
    ):
        frame = frame.f_back
    return f"{frame.f_code.co_filename}:{frame.f_lineno}"


def _refuse(name: str) -> Callable[..., NoReturn]:
    def refuse(self: VirtualEventLoop, *args: object, **kwargs: object) -> NoReturn:
        raise UnsupportedOnVirtualClock(
            f"loop.{name}() does real I/O, which the virtual clock cannot wait for (it has no"
            " selector and never sleeps); run this program on the wall clock:"
            " pacexec.run(main, clock='wall')"
        )

    refuse.__name__ = refuse.__qualname__ = name
    return refuse


for _name in _REAL_IO:
    setattr(VirtualEventLoop, _name, _refuse(_name))


def hold(loop: asyncio.AbstractEventLoop | None = None) -> Hold:
    """Register outside work with ``loop`` (default: the running loop); no-op on the wall clock."""
    loop = asyncio.get_running_loop() if loop is None else loop
    return loop.hold() if isinstance(loop, VirtualEventLoop) else Hold(None)


def is_virtual(loop: asyncio.AbstractEventLoop | None = None) -> bool:
    """Whether ``loop`` (default: the running loop) is a :class:`VirtualEventLoop`."""
    return isinstance(asyncio.get_running_loop() if loop is None else loop, VirtualEventLoop)
