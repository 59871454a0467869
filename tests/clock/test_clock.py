"""The virtual clock, stated rule by rule: each test is one sentence of its specification."""

from __future__ import annotations

import asyncio
import contextlib
import gc
import heapq
import inspect
import itertools
import math
import selectors
import signal
import socket
import sys
import threading
import time
from collections.abc import AsyncIterator, Coroutine
from typing import Any, Literal, TypeVar

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pacexec import DeadlockError, LivelockError, UnsupportedOnVirtualClock
from pacexec._clock import (
    DEFAULT_MAX_IDLE_ITERATIONS,
    Hold,
    VirtualEventLoop,
    charge,
    compute,
    hold,
    is_virtual,
    run,
)
from pacexec._clock.reports import REAL_IO as _REAL_IO
from pacexec._clock.wall import WALL_MAX_WAIT, _ShortWaitSelector

T = TypeVar("T")
Log = list[tuple[float, str]]


def on_virtual(main: Coroutine[Any, Any, T], **kwargs: Any) -> T:
    """Run ``main`` on a fresh virtual loop and close it."""
    loop = VirtualEventLoop(**kwargs)
    try:
        return loop.run_until_complete(main)
    finally:
        loop.close()


def now() -> float:
    return asyncio.get_running_loop().time()


class TestAutojump:
    def test_time_starts_at_zero(self) -> None:
        """A new loop's clock reads 0.0, before and while it runs."""
        loop = VirtualEventLoop()
        assert loop.time() == 0.0
        assert loop.run_until_complete(asyncio.sleep(0, "x")) == "x"
        assert loop.time() == 0.0
        loop.close()

    def test_time_starts_where_asked(self) -> None:
        """``start`` sets the first instant."""
        loop = VirtualEventLoop(start=12.5)
        assert loop.time() == 12.5
        assert loop.time_ns() == 12_500_000_000
        loop.close()

    def test_sleeps_end_at_their_instants_in_no_real_time(self) -> None:
        """A day of sleeping takes no real time, and each wake-up comes at its exact instant."""
        log: Log = []

        async def main() -> None:
            log.append((now(), "start"))
            await asyncio.sleep(2)
            log.append((now(), "arrive"))
            await asyncio.sleep(86_400)
            log.append((now(), "next day"))

        began = time.perf_counter()
        on_virtual(main())
        assert time.perf_counter() - began < 1.0
        assert log == [(0.0, "start"), (2.0, "arrive"), (86_402.0, "next day")]

    def test_time_jumps_only_when_nothing_is_ready(self) -> None:
        """While callbacks are ready the clock stays; it jumps once they have all run."""
        log: Log = []

        async def busy(name: str) -> None:
            for _ in range(3):
                await asyncio.sleep(0)
                log.append((now(), name))

        async def main() -> None:
            async with asyncio.TaskGroup() as tg:
                tg.create_task(busy("a"))
                tg.create_task(busy("b"))
                tg.create_task(asyncio.sleep(1))
            log.append((now(), "end"))

        on_virtual(main())
        assert log == [(0.0, "a"), (0.0, "b")] * 3 + [(1.0, "end")]


class TestExactTime:
    def test_a_hundred_thousand_sleeps_of_ten_ms_end_at_exactly_1000(self) -> None:
        """100,000 sleeps of 0.01 s end at exactly 1000.0, with no float drift."""

        async def main() -> float:
            for _ in range(100_000):
                await asyncio.sleep(0.01)
            return now()

        loop = VirtualEventLoop()
        assert loop.run_until_complete(main()) == 1000.0
        assert loop.time_ns() == 1_000 * 10**9
        loop.close()

    def test_a_start_near_the_unix_epoch_keeps_nanoseconds(self) -> None:
        """Starting at 1.7e9 s, a thousand 1 ms sleeps add exactly 1 s, to the nanosecond."""
        start = 1_700_000_000.0

        async def main() -> None:
            for _ in range(1_000):
                await asyncio.sleep(0.001)

        loop = VirtualEventLoop(start=start)
        loop.run_until_complete(main())
        assert loop.time_ns() == 1_700_000_001_000_000_000
        assert loop.time() == start + 1.0
        loop.close()

    def test_time_ns_is_the_integer_clock_and_time_its_rounding(self) -> None:
        """``time()`` is ``time_ns() / 1e9``, correctly rounded, even past 2**53 ns."""

        async def main() -> tuple[int, float]:
            await asyncio.sleep(0.000_000_001)  # 1 ns, the resolution
            loop = asyncio.get_running_loop()
            assert isinstance(loop, VirtualEventLoop)
            return loop.time_ns(), loop.time()

        ns, seconds = on_virtual(main(), start=1_700_000_000.5)
        assert ns == 1_700_000_000_500_000_001
        assert seconds == ns / 10**9

    def test_call_at_lands_on_the_nanosecond_of_time_plus_delay(self) -> None:
        """``call_at(loop.time() + d)`` fires where ``call_later(d)`` does, even near 1.7e9 s."""
        fired: list[tuple[str, int]] = []
        loop = VirtualEventLoop(start=1_700_000_000.0)
        loop.call_at(loop.time() + 0.25, lambda: fired.append(("at", loop.time_ns())))
        loop.call_later(0.25, lambda: fired.append(("later", loop.time_ns())))
        loop.call_later(0.5, loop.stop)
        loop.run_forever()
        loop.close()
        assert fired == [("at", 1_700_000_000_250_000_000), ("later", 1_700_000_000_250_000_000)]

    def test_a_deadline_in_the_past_counts_as_now(self) -> None:
        """A negative delay or a past deadline fires now: time never runs backwards."""
        loop = VirtualEventLoop(start=5.0)
        fired: list[float] = []
        loop.call_at(1.0, lambda: fired.append(loop.time()))
        loop.call_later(-3, lambda: fired.append(loop.time()))
        loop.call_later(-math.inf, lambda: fired.append(loop.time()))
        loop.call_soon(loop.stop)
        loop.run_forever()
        loop.close()
        assert fired == [5.0, 5.0, 5.0]

    def test_an_infinite_deadline_never_comes(self) -> None:
        """``call_later(inf)`` is never due: its handle says ``when() == inf`` and time stays."""
        loop = VirtualEventLoop()
        handle = loop.call_later(math.inf, pytest.fail)
        assert handle.when() == math.inf
        loop.call_later(1e300, pytest.fail)
        assert loop.run_until_complete(asyncio.sleep(3, "ok")) == "ok"
        assert loop.time() == 3.0
        handle.cancel()
        loop.close()


class TestOrder:
    def test_timers_at_one_instant_run_in_scheduling_order(self) -> None:
        """Timers due at the same instant run first-scheduled first, whatever their API."""
        loop = VirtualEventLoop()
        order: list[str] = []
        for name in "abc":
            loop.call_later(1.0, order.append, name)
        loop.call_at(1.0, order.append, "d")
        loop.call_later(0.5, loop.call_later, 0.5, order.append, "e")  # scheduled at 0.5
        loop.call_later(2.0, loop.stop)
        loop.run_forever()
        loop.close()
        assert order == ["a", "b", "c", "d", "e"]

    def test_call_soon_callbacks_run_in_order(self) -> None:
        """``call_soon`` is first in, first out."""
        loop = VirtualEventLoop()
        order: list[int] = []
        for i in range(100):
            loop.call_soon(order.append, i)
        loop.call_soon(loop.stop)
        loop.run_forever()
        loop.close()
        assert order == list(range(100))

    def test_due_timers_queue_behind_callbacks_already_ready(self) -> None:
        """A timer falling due joins the ready queue behind the callbacks already there."""
        loop = VirtualEventLoop()
        order: list[str] = []

        def first() -> None:
            order.append("first")
            loop.call_later(0, order.append, "timer")  # due now
            loop.call_soon(order.append, "soon")

        loop.call_soon(first)
        loop.call_later(1, loop.stop)
        loop.run_forever()
        loop.close()
        assert order == ["first", "soon", "timer"]

    def test_cancelled_timers_and_handles_do_not_run(self) -> None:
        """A cancelled handle is skipped, and a heap of cancelled timers is swept away."""
        loop = VirtualEventLoop()
        ran: list[int] = []
        timers = [loop.call_later(i + 1, ran.append, i) for i in range(1_000)]
        for timer in timers[:-1]:
            timer.cancel()
        loop.call_soon(ran.append, -1).cancel()
        loop.call_later(0.5, lambda: None)  # a jump sweeps the cancelled timers away
        loop.call_later(2_000, loop.stop)
        loop.run_forever()
        assert ran == [999]
        assert loop._buckets == {}
        assert loop._instants == []
        assert (loop._pending_timers(), loop._cancelled_timers) == (0, 0)
        loop.close()

    def test_the_same_program_gives_the_same_trace_twice(self) -> None:
        """Determinism: producers, consumers, timeouts and cancellations, twice, same trace."""

        async def program() -> Log:
            log: Log = []
            queue: asyncio.Queue[int] = asyncio.Queue(maxsize=2)

            async def producer(name: str, period: float) -> None:
                for i in range(20):
                    await asyncio.sleep(period)
                    await queue.put(i)
                    log.append((now(), f"{name} put {i}"))

            async def consumer(name: str) -> None:
                while True:
                    try:
                        async with asyncio.timeout(0.05):
                            item = await queue.get()
                    except TimeoutError:
                        log.append((now(), f"{name} timed out"))
                        continue
                    log.append((now(), f"{name} got {item}"))
                    await asyncio.sleep(0.013 * (item % 3))

            consumers = [asyncio.create_task(consumer(f"c{i}")) for i in range(3)]
            async with asyncio.TaskGroup() as tg:
                tg.create_task(producer("p1", 0.01))
                tg.create_task(producer("p2", 0.017))
            await asyncio.sleep(0.2)
            for task in consumers:
                task.cancel()
            await asyncio.gather(*consumers, return_exceptions=True)
            log.append((now(), "end"))
            return log

        first, second = on_virtual(program()), on_virtual(program())
        assert first == second
        assert len(first) > 80


class TestAsyncioWorksUnchanged:
    def test_call_later_and_call_at_return_timer_handles(self) -> None:
        """Timer handles tell their deadline and can be cancelled like asyncio's own."""
        loop = VirtualEventLoop(start=10.0)
        handle = loop.call_later(2.5, pytest.fail)
        assert isinstance(handle, asyncio.TimerHandle)
        assert handle.when() == 12.5
        handle.cancel()
        assert handle.cancelled()
        assert loop.call_at(11.0, lambda: None).when() == 11.0
        loop.close()

    def test_wait_for_times_out_at_its_deadline_or_returns_the_result(self) -> None:
        """``wait_for`` times out exactly at its deadline, or returns what finished first."""
        log: Log = []

        async def main() -> None:
            with pytest.raises(TimeoutError):
                await asyncio.wait_for(asyncio.sleep(10), timeout=1.5)
            log.append((now(), "timed out"))
            result = await asyncio.wait_for(asyncio.sleep(1, "slept"), timeout=2)
            log.append((now(), result))

        on_virtual(main())
        assert log == [(1.5, "timed out"), (2.5, "slept")]

    def test_timeout_and_timeout_at_expire_on_time_and_can_be_rescheduled(self) -> None:
        """``timeout`` and ``timeout_at`` fire at their instants; ``reschedule`` moves them."""
        log: Log = []

        async def main() -> None:
            with contextlib.suppress(TimeoutError):
                async with asyncio.timeout(0.3):
                    await asyncio.sleep(1)
            log.append((now(), "timeout"))
            with contextlib.suppress(TimeoutError):
                async with asyncio.timeout_at(now() + 0.2) as cm:
                    cm.reschedule(now() + 0.7)
                    await asyncio.sleep(5)
            log.append((now(), "rescheduled"))
            async with asyncio.timeout(None):
                await asyncio.sleep(1)
            log.append((now(), "no timeout"))

        on_virtual(main())
        assert log == [(0.3, "timeout"), (1.0, "rescheduled"), (2.0, "no timeout")]

    def test_a_task_group_cancels_the_siblings_of_a_failing_task(self) -> None:
        """In a ``TaskGroup`` one failure cancels the others at that instant."""
        log: Log = []

        async def worker(name: str, delay: float, fail: bool = False) -> None:
            try:
                await asyncio.sleep(delay)
            except asyncio.CancelledError:
                log.append((now(), f"{name} cancelled"))
                raise
            if fail:
                raise ValueError(name)
            log.append((now(), f"{name} done"))

        async def main() -> None:
            try:
                async with asyncio.TaskGroup() as tg:
                    tg.create_task(worker("a", 1))
                    tg.create_task(worker("b", 2, fail=True))
                    tg.create_task(worker("c", 3))
            except* ValueError as group:
                log.append((now(), f"failed: {group.exceptions!r}"))

        on_virtual(main())
        assert log == [(1.0, "a done"), (2.0, "c cancelled"), (2.0, "failed: (ValueError('b'),)")]

    def test_gather_collects_results_in_argument_order(self) -> None:
        """``gather`` returns results in argument order, at the instant of the slowest."""

        async def main() -> tuple[list[str], float]:
            results = await asyncio.gather(asyncio.sleep(3, "a"), asyncio.sleep(1, "b"))
            return list(results), now()

        assert on_virtual(main()) == (["a", "b"], 3.0)

    def test_shield_keeps_the_inner_task_running_when_the_outer_is_cancelled(self) -> None:
        """``shield``: cancelling the waiter leaves the shielded work to finish on time."""
        log: Log = []

        async def work() -> None:
            await asyncio.sleep(2)
            log.append((now(), "work done"))

        async def main() -> None:
            inner = asyncio.create_task(work())
            with pytest.raises(TimeoutError):
                await asyncio.wait_for(asyncio.shield(inner), timeout=1)
            log.append((now(), "gave up waiting"))
            await inner

        on_virtual(main())
        assert log == [(1.0, "gave up waiting"), (2.0, "work done")]

    def test_cancellation_reaches_a_sleeping_task_at_once(self) -> None:
        """``task.cancel()`` interrupts a sleep at the instant of the cancel."""
        log: Log = []

        async def sleeper() -> None:
            try:
                await asyncio.sleep(100)
            finally:
                log.append((now(), "interrupted"))

        async def main() -> None:
            task = asyncio.create_task(sleeper())
            await asyncio.sleep(4)
            task.cancel()
            with pytest.raises(asyncio.CancelledError):
                await task
            log.append((now(), "main"))

        on_virtual(main())
        assert log == [(4.0, "interrupted"), (4.0, "main")]

    def test_queue_event_condition_and_semaphore_synchronise_tasks(self) -> None:
        """Queues, events, conditions and semaphores hand over control at the right instants."""
        log: Log = []

        async def main() -> None:
            queue: asyncio.Queue[str] = asyncio.Queue()
            event = asyncio.Event()
            condition = asyncio.Condition()
            semaphore = asyncio.Semaphore(2)
            state = {"ready": False}

            async def producer() -> None:
                await asyncio.sleep(1)
                await queue.put("item")
                await asyncio.sleep(1)
                event.set()
                await asyncio.sleep(1)
                async with condition:
                    state["ready"] = True
                    condition.notify_all()

            async def consumer() -> None:
                item = await queue.get()
                log.append((now(), item))
                await event.wait()
                log.append((now(), "event"))
                async with condition:
                    await condition.wait_for(lambda: state["ready"])
                log.append((now(), "condition"))

            async def limited(name: str) -> None:
                async with semaphore:
                    await asyncio.sleep(1)
                    log.append((now(), name))

            async with asyncio.TaskGroup() as tg:
                tg.create_task(producer())
                tg.create_task(consumer())
            async with asyncio.TaskGroup() as tg:
                for name in ("s1", "s2", "s3"):
                    tg.create_task(limited(name))

        on_virtual(main())
        assert log == [
            (1.0, "item"),
            (2.0, "event"),
            (3.0, "condition"),
            (4.0, "s1"),
            (4.0, "s2"),
            (5.0, "s3"),
        ]

    def test_an_abandoned_async_generator_is_finalised_on_the_loop(self) -> None:
        """An async generator left mid-iteration is closed by the loop, its finally awaited."""
        log: Log = []

        async def ticks() -> AsyncIterator[int]:
            try:
                for i in itertools.count():
                    await asyncio.sleep(1)
                    yield i
            finally:
                await asyncio.sleep(0.5)
                log.append((now(), "generator closed"))

        async def main() -> None:
            async for i in ticks():
                if i == 2:
                    break
            gc.collect()
            await asyncio.sleep(10)
            log.append((now(), "main done"))

        on_virtual(main())
        assert log == [(3.5, "generator closed"), (13.0, "main done")]

    def test_shutdown_asyncgens_closes_generators_still_suspended(self) -> None:
        """``run`` ends with ``shutdown_asyncgens``, which closes generators still suspended."""
        log: Log = []
        kept: list[AsyncIterator[int]] = []

        async def numbers() -> AsyncIterator[int]:
            try:
                yield 1
                yield 2
            finally:
                await asyncio.sleep(1)
                log.append((now(), "closed"))

        async def main() -> None:
            generator = numbers()
            kept.append(generator)
            assert await anext(generator) == 1
            await asyncio.sleep(5)
            log.append((now(), "main done"))

        run(main())
        assert log == [(5.0, "main done"), (6.0, "closed")]

    def test_shutdown_default_executor_waits_for_its_threads(self) -> None:
        """``shutdown_default_executor`` (explicit, or in ``run``) is outside work, no deadlock."""

        async def main() -> float:
            assert await asyncio.to_thread(sum, [1, 2, 3]) == 6
            await asyncio.get_running_loop().shutdown_default_executor()
            return now()

        assert run(main()) == 0.0

        async def leave_the_executor() -> None:
            await asyncio.to_thread(time.sleep, 0.01)

        run(leave_the_executor())

    def test_a_failing_callback_goes_to_the_exception_handler(self) -> None:
        """An exception in a callback reaches the loop's exception handler; the loop goes on."""
        loop = VirtualEventLoop()
        seen: list[dict[str, Any]] = []
        loop.set_exception_handler(lambda _loop, context: seen.append(context))

        def boom() -> None:
            raise RuntimeError("boom")

        loop.call_later(1, boom)
        loop.run_until_complete(asyncio.sleep(2))
        loop.close()
        assert len(seen) == 1
        assert seen[0]["message"].startswith("Exception in callback TestAsyncioWorksUnchanged")
        assert isinstance(seen[0]["exception"], RuntimeError)
        assert isinstance(seen[0]["handle"], asyncio.TimerHandle)

    def test_debug_mode_keeps_asyncio_s_checks_and_tracebacks(self) -> None:
        """With ``debug=True`` handles record where they were made and coroutines are refused."""

        async def main() -> None:
            loop = asyncio.get_running_loop()
            errors: list[dict[str, Any]] = []
            loop.set_exception_handler(lambda _loop, context: errors.append(context))
            assert loop.get_debug()
            handle = loop.call_later(1, print)
            assert handle._source_traceback  # type: ignore[attr-defined]
            handle.cancel()
            coroutine = asyncio.sleep(1)
            with pytest.raises(TypeError, match="coroutines cannot be used with call_soon"):
                loop.call_soon(coroutine)  # type: ignore[arg-type]
            with pytest.raises(TypeError, match="coroutines cannot be used with call_later"):
                loop.call_at(1, coroutine)  # type: ignore[arg-type]
            coroutine.close()
            await asyncio.sleep(2)
            assert errors == []  # what was refused was not scheduled

        run(main(), debug=True)

    def test_it_runs_under_asyncio_runner_with_a_loop_factory(self) -> None:
        """``asyncio.Runner(loop_factory=VirtualEventLoop)`` runs a coroutine on it."""

        async def main() -> tuple[str, float]:
            await asyncio.sleep(60)
            return type(asyncio.get_running_loop()).__name__, now()

        with asyncio.Runner(loop_factory=VirtualEventLoop) as runner:
            assert runner.run(main()) == ("VirtualEventLoop", 60.0)

    def test_close_is_clean_and_final(self) -> None:
        """``close`` drops pending work; a closed loop refuses new callbacks but tells the time."""
        loop = VirtualEventLoop(start=3.0)
        loop.call_later(1, pytest.fail)
        loop.call_soon(pytest.fail)
        loop.close()
        loop.close()
        assert loop.is_closed()
        assert loop.time() == 3.0
        with pytest.raises(RuntimeError, match="closed"):
            loop.call_soon(print)
        with pytest.raises(RuntimeError, match="closed"):
            loop.call_later(1, print)


class TestDeadlock:
    def test_waiting_for_what_never_comes_raises_at_once_naming_the_tasks(self) -> None:
        """Nothing ready, no timer, no outside work: ``DeadlockError`` names each task and line."""

        async def waiter(event: asyncio.Event) -> None:
            await event.wait()

        async def main() -> None:
            event = asyncio.Event()
            task = asyncio.create_task(waiter(event), name="the-waiter")
            await asyncio.sleep(7)
            await task

        began = time.perf_counter()
        with pytest.raises(DeadlockError) as caught:
            run(main())
        assert time.perf_counter() - began < 5
        message = str(caught.value)
        assert message.startswith("deadlock at t=7.0 s: no callback is ready")
        assert "2 waiting task(s)" in message
        assert f"task 'the-waiter' awaits at {__file__}:" in message
        assert "in waiter -> " in message
        assert "locks.py" in message
        line = waiter.__code__.co_firstlineno + 1
        assert f"{__file__}:{line} in waiter" in message
        assert "task 'Task-" in message

    def test_a_task_sleeping_for_ever_counts_as_waiting(self) -> None:
        """``sleep(inf)`` never wakes, so alone it is a deadlock, not an endless jump."""
        with pytest.raises(DeadlockError, match="1 waiting task"):
            on_virtual(asyncio.sleep(math.inf))

    def test_run_forever_with_nothing_to_do_is_a_deadlock(self) -> None:
        """A loop run with nothing scheduled says so instead of hanging."""
        loop = VirtualEventLoop()
        with pytest.raises(DeadlockError, match="0 waiting task"):
            loop.run_forever()
        assert not loop.is_running()
        loop.close()

    def test_a_stop_before_running_runs_one_iteration_and_no_deadlock(self) -> None:
        """``stop()`` then ``run_forever()`` runs what is ready once and returns, as in asyncio."""
        loop = VirtualEventLoop()
        loop.stop()
        loop.run_forever()
        loop.close()


class TestOutsideWork:
    def test_time_waits_for_run_in_executor(self) -> None:
        """While an executor job runs, time stands still; timers fire after it returns."""
        log: Log = []

        async def ticker() -> None:
            await asyncio.sleep(1)
            log.append((now(), "tick"))

        async def main() -> None:
            loop = asyncio.get_running_loop()
            task = asyncio.create_task(ticker())
            await asyncio.sleep(0)
            result = await loop.run_in_executor(None, sum, [1, 2, 3])
            log.append((now(), f"job returned {result}"))
            await loop.run_in_executor(None, time.sleep, 0.05)
            await asyncio.to_thread(time.sleep, 0.02)
            log.append((now(), "to_thread returned"))
            await task

        began = time.perf_counter()
        on_virtual(main())
        assert time.perf_counter() - began >= 0.07
        assert log == [(0.0, "job returned 6"), (0.0, "to_thread returned"), (1.0, "tick")]

    def test_a_hold_waits_for_a_threadsafe_callback(self) -> None:
        """Work registered with ``hold()`` holds time until it calls back from its thread."""
        log: Log = []

        async def main() -> None:
            loop = asyncio.get_running_loop()
            future: asyncio.Future[str] = loop.create_future()
            loop.call_later(1, log.append, (1.0, "timer"))

            def worker() -> None:
                time.sleep(0.05)
                loop.call_soon_threadsafe(future.set_result, "from thread")

            thread = threading.Thread(target=worker)
            with hold():
                thread.start()
                log.append((now(), await future))
            thread.join()
            await asyncio.sleep(2)

        on_virtual(main())
        assert log == [(0.0, "from thread"), (1.0, "timer")]

    def test_a_hold_released_from_another_thread_lets_time_move(self) -> None:
        """Releasing a hold from any thread wakes the loop, which then jumps on."""
        loop = VirtualEventLoop()
        token = loop.hold()
        threading.Timer(0.05, token.release).start()
        began = time.perf_counter()
        loop.run_until_complete(asyncio.sleep(1))
        assert time.perf_counter() - began >= 0.04
        assert loop.time() == 1.0
        token.release()  # a second release does nothing
        assert not loop._outside.holds
        loop.close()

    def test_waiting_for_outside_work_does_not_spin(self) -> None:
        """The loop blocks on a threading primitive: a real wait uses next to no CPU."""
        loop = VirtualEventLoop()
        token = loop.hold()
        threading.Timer(0.3, token.release).start()
        cpu = time.thread_time()
        loop.run_until_complete(asyncio.sleep(1))
        assert time.thread_time() - cpu < 0.1
        loop.close()

    def test_unregistered_thread_work_does_not_hold_time(self) -> None:
        """Threads not registered are not waited for: with nothing else pending, a deadlock."""

        async def main() -> None:
            future = asyncio.get_running_loop().create_future()
            await future

        with pytest.raises(DeadlockError):
            on_virtual(main())

    def test_hold_does_nothing_on_the_wall_clock(self) -> None:
        """``hold()`` on asyncio's own loop returns an inert hold."""

        async def main() -> Hold:
            with hold() as token:
                await asyncio.sleep(0)
            return token

        assert isinstance(run(main(), clock="wall"), Hold)


class TestRealIO:
    @pytest.mark.parametrize("name", _REAL_IO)
    def test_each_real_io_method_is_refused_naming_itself_and_the_wall_clock(
        self, name: str
    ) -> None:
        """Each socket, pipe, subprocess, DNS and signal method raises, naming clock='wall'."""
        loop = VirtualEventLoop()
        with pytest.raises(UnsupportedOnVirtualClock, match=rf"loop\.{name}\(\).*clock='wall'"):
            getattr(loop, name)(None, None)
        loop.close()

    def test_every_io_method_of_the_abstract_loop_is_in_the_refused_list(self) -> None:
        """No I/O method of ``AbstractEventLoop`` slips through to ``BaseEventLoop``."""
        prefixes = ("sock_", "create_", "connect_", "subprocess_", "add_", "remove_", "get")
        io = {
            name
            for name in vars(asyncio.AbstractEventLoop)
            if name.startswith(prefixes) and name not in {"create_future", "create_task"}
        }
        io -= {"get_debug", "get_exception_handler", "get_task_factory"}
        assert io | {"sendfile", "start_tls"} == set(_REAL_IO)

    def test_asyncio_s_high_level_io_is_refused(self) -> None:
        """``open_connection``, ``start_server``, subprocesses and signal handlers are refused."""

        async def main() -> None:
            loop = asyncio.get_running_loop()
            with pytest.raises(UnsupportedOnVirtualClock, match="create_connection"):
                await asyncio.open_connection("127.0.0.1", 9)
            with pytest.raises(UnsupportedOnVirtualClock, match="create_server"):
                await asyncio.start_server(lambda r, w: None, "127.0.0.1", 0)
            with pytest.raises(UnsupportedOnVirtualClock, match="subprocess_exec"):
                await asyncio.create_subprocess_exec(sys.executable, "-c", "pass")
            with pytest.raises(UnsupportedOnVirtualClock, match="add_signal_handler"):
                loop.add_signal_handler(signal.SIGUSR1, print)
            with socket.socket() as sock, pytest.raises(UnsupportedOnVirtualClock, match="recv"):
                await loop.sock_recv(sock, 1)

        run(main())

    def test_the_wall_clock_does_real_tcp(self) -> None:
        """On ``clock='wall'`` a loopback TCP echo works, as the executive's TCP example needs."""

        async def main() -> bytes:
            async def echo(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
                writer.write(await reader.readline())
                await writer.drain()
                writer.close()
                await writer.wait_closed()

            server = await asyncio.start_server(echo, "127.0.0.1", 0)
            port = server.sockets[0].getsockname()[1]
            async with server:
                reader, writer = await asyncio.open_connection("127.0.0.1", port)
                writer.write(b"ping\n")
                answer = await reader.readline()
                writer.close()
                await writer.wait_closed()
            return answer

        assert run(main(), clock="wall") == b"ping\n"


class TestLivelock:
    def test_spinning_at_one_instant_raises_naming_the_spinner(self) -> None:
        """Tasks that only ``sleep(0)`` while waiting for time raise ``LivelockError``."""

        async def spinner(flag: list[bool]) -> None:
            while not flag:  # noqa: ASYNC110 - the busy wait is the point
                await asyncio.sleep(0)

        async def main() -> None:
            flag: list[bool] = []
            task = asyncio.create_task(spinner(flag), name="spinner")
            await asyncio.sleep(1)
            flag.append(True)
            await task

        with pytest.raises(LivelockError) as caught:
            run(main(), max_idle_iterations=1_000)
        message = str(caught.value)
        assert message.startswith("livelock at t=0.0 s: 1001 loop iterations in a row")
        assert "more than max_idle_iterations=1000;" in message
        assert f"task 'spinner' at {__file__}:" in message

    def test_busy_work_below_the_limit_is_fine_and_time_moving_resets_the_count(self) -> None:
        """The count is of iterations in a row at one instant; each jump starts it again."""

        async def main() -> float:
            for _ in range(10):
                for _ in range(900):
                    await asyncio.sleep(0)
                await asyncio.sleep(1)
            return now()

        assert run(main(), max_idle_iterations=1_000) == 10.0

    def test_the_limit_must_be_positive_and_defaults_to_a_million(self) -> None:
        """``max_idle_iterations`` is at least 1; the default is 1,000,000."""
        assert DEFAULT_MAX_IDLE_ITERATIONS == 1_000_000
        with pytest.raises(ValueError, match="at least 1, got 0"):
            VirtualEventLoop(max_idle_iterations=0)


class TestRun:
    def test_the_wall_loop_waits_in_short_slices_while_a_timer_pends(self) -> None:
        """A long wait for I/O is cut into slices, so kernel timer slack cannot pile up."""
        with _ShortWaitSelector() as selector:
            begin = time.perf_counter()
            assert selector.select(5.0) == []
            waited = time.perf_counter() - begin
        assert waited < 20 * WALL_MAX_WAIT

    def test_near_a_timer_the_wall_loop_blocks_whole_milliseconds_then_polls(
        self, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        """epoll counts whole ms and selectors rounds a timeout up: a timer would fire up to
        1 ms late. Near one, the selector blocks for the whole ms before it, then polls."""
        clock = [100.0]
        waits: list[float | None] = []

        def fake_select(self: object, timeout: float | None = None) -> list[object]:
            waits.append(timeout)
            clock[0] += (timeout or 0.0) + 0.0004  # every wait overruns a little
            return []

        with _ShortWaitSelector() as selector:
            selector.clock = lambda: clock[0]
            monkeypatch.setattr(selectors.DefaultSelector, "select", fake_select)
            selector.select(0.0043)
            assert waits[0] == pytest.approx(0.002)  # 4.3 ms - 1.5 ms, whole ms
            assert waits[1:]
            assert all(w == 0 for w in waits[1:])
            assert clock[0] >= 100.0043  # ... until the timer's instant, not before
            assert clock[0] - 100.0043 <= 0.0004 + 1e-12
            waits.clear()
            selector.select(5.0)  # far from a timer: one short wait
            assert waits == [WALL_MAX_WAIT]
            waits.clear()
            selector.select(0.001)  # within the last 1.5 ms: polls at once
            assert waits
            assert all(w == 0 for w in waits)
            monkeypatch.undo()

    def test_run_on_the_wall_clock_uses_the_short_wait_loop(self) -> None:
        async def main() -> tuple[bool, bool]:
            loop = asyncio.get_running_loop()
            selector = loop._selector  # type: ignore[attr-defined]
            return isinstance(loop, asyncio.SelectorEventLoop), type(selector) is _ShortWaitSelector

        assert run(main(), clock="wall") == (True, True)

    def test_run_returns_the_result_on_either_clock(self) -> None:
        """``run`` is ``asyncio.run`` on the virtual clock by default, or on the wall clock."""

        async def main() -> tuple[bool, float]:
            await asyncio.sleep(0.01)
            return is_virtual(), now()

        assert run(main()) == (True, 0.01)
        assert run(main(), start=100.0) == (True, 100.01)
        virtual, _ = run(main(), clock="wall")
        assert not virtual

    def test_run_propagates_the_exception_of_main(self) -> None:
        """An exception in ``main`` comes out of ``run``."""

        async def main() -> None:
            await asyncio.sleep(1)
            raise KeyError("lost")

        with pytest.raises(KeyError, match="lost"):
            run(main())

    def test_the_clock_argument_is_validated(self) -> None:
        """An unknown clock is a ``ValueError`` naming the choices, and ``main`` is closed."""
        main = asyncio.sleep(1)
        with pytest.raises(ValueError, match=r"clock must be one of \('virtual', 'wall'\)"):
            run(main, clock="sundial")  # type: ignore[arg-type]
        assert inspect.getcoroutinestate(main) == "CORO_CLOSED"  # so no "never awaited" warning

    def test_virtual_only_options_are_refused_on_the_wall_clock(self) -> None:
        """``start`` and ``max_idle_iterations`` make no sense on the wall clock."""
        with pytest.raises(ValueError, match="apply to clock='virtual' only"):
            run(asyncio.sleep(0), clock="wall", start=5.0)
        with pytest.raises(ValueError, match="apply to clock='virtual' only"):
            run(asyncio.sleep(0), clock="wall", max_idle_iterations=5)

    def test_is_virtual_tells_the_loops_apart(self) -> None:
        """``is_virtual`` is true of a ``VirtualEventLoop`` only; without a loop it raises."""
        loop = VirtualEventLoop()
        other = asyncio.new_event_loop()
        assert is_virtual(loop)
        assert not is_virtual(other)
        loop.close()
        other.close()
        with pytest.raises(RuntimeError, match="no running event loop"):
            is_virtual()


class TestCharge:
    def test_charge_advances_the_virtual_clock_while_others_run(self) -> None:
        """``charge(T)`` costs T seconds of virtual time, like a sleep, others running meanwhile."""
        log: Log = []

        async def other() -> None:
            await asyncio.sleep(0.5)
            log.append((now(), "other"))

        async def main() -> None:
            task = asyncio.create_task(other())
            await charge(1.25)
            log.append((now(), "charged"))
            await task

        run(main())
        assert log == [(0.5, "other"), (1.25, "charged")]

    def test_charge_sleeps_on_the_wall_clock(self) -> None:
        """On the wall clock ``charge(T)`` sleeps T."""

        async def main() -> float:
            began = now()
            await charge(0.05)
            return now() - began

        assert run(main(), clock="wall") >= 0.045

    @pytest.mark.parametrize("bad", [-1.0, math.inf, math.nan])
    def test_charge_refuses_negative_or_infinite_costs(self, bad: float) -> None:
        """A cost is a finite number of seconds, at least 0."""
        with pytest.raises(ValueError, match=r"seconds must be finite and >= 0"):
            run(charge(bad))


class TestCompute:
    def test_a_modelled_cost_runs_fn_inline_with_time_frozen_then_advances(self) -> None:
        """``compute(fn, cost=c)``: fn sees the time of the call, and the call ends c later."""
        log: Log = []

        def fn() -> int:
            log.append((now(), "fn runs"))
            return 42

        async def main() -> None:
            await asyncio.sleep(1)
            result = await compute(fn, cost=0.75)
            log.append((now(), f"returned {result}"))

        run(main())
        assert log == [(1.0, "fn runs"), (1.75, "returned 42")]

    def test_a_measured_cost_charges_factor_times_the_cpu_time(self) -> None:
        """``compute(fn, factor=k)`` charges k times the CPU time fn used."""

        def burn() -> int:
            began = time.thread_time()
            while time.thread_time() - began < 0.02:
                pass
            return 7

        async def main() -> tuple[int, float]:
            return await compute(burn, factor=10.0), now()

        result, elapsed = run(main())
        assert result == 7
        assert 0.2 <= elapsed < 2.0

    def test_exactly_one_of_cost_and_factor_is_required(self) -> None:
        """Neither, or both, is a ``TypeError``; a negative one a ``ValueError``."""

        async def main() -> None:
            with pytest.raises(TypeError, match="exactly one of cost and factor"):
                await compute(int)
            with pytest.raises(TypeError, match="exactly one of cost and factor"):
                await compute(int, cost=1, factor=1)
            with pytest.raises(ValueError, match="cost must be finite and >= 0, got -1"):
                await compute(int, cost=-1)

        run(main())

    @pytest.mark.parametrize("clock", ["virtual", "wall"])
    def test_an_exception_in_fn_propagates_uncharged(
        self, clock: Literal["virtual", "wall"]
    ) -> None:
        """If fn raises, ``compute`` raises the same on either clock, and charges nothing."""

        def fail() -> None:
            raise ZeroDivisionError("planner")

        async def main() -> float:
            began = now()
            with pytest.raises(ZeroDivisionError, match="planner"):
                await compute(fail, cost=5)
            return now() - began

        assert run(main(), clock=clock) < 1.0

    def test_cancelling_a_compute_while_it_waits_propagates(self) -> None:
        """A compute cancelled during its charge raises ``CancelledError`` at that instant."""
        log: Log = []

        async def main() -> None:
            task = asyncio.create_task(compute(lambda: "plan", cost=10))
            await asyncio.sleep(3)
            task.cancel()
            with pytest.raises(asyncio.CancelledError):
                await task
            log.append((now(), "cancelled"))

        run(main())
        assert log == [(3.0, "cancelled")]

    def test_on_the_wall_clock_fn_runs_in_a_thread_and_others_keep_running(self) -> None:
        """On the wall clock fn runs off the loop; the call lasts max(cost, fn's own time)."""

        async def main() -> tuple[bool, int, float]:
            ticks = 0

            async def ticker() -> None:
                nonlocal ticks
                while True:
                    await asyncio.sleep(0.01)
                    ticks += 1

            loop_thread = threading.get_ident()
            task = asyncio.create_task(ticker())
            began = now()

            def fn() -> bool:
                time.sleep(0.06)
                return threading.get_ident() != loop_thread

            off_loop = await compute(fn, cost=0.1)
            elapsed = now() - began
            task.cancel()
            return off_loop, ticks, elapsed

        off_loop, ticks, elapsed = run(main(), clock="wall")
        assert off_loop
        assert ticks >= 3
        assert 0.095 <= elapsed < 1.0

    def test_on_the_wall_clock_a_slow_fn_is_not_charged_again(self) -> None:
        """When fn took longer than its charge, the call returns as soon as fn does."""

        async def main() -> float:
            began = now()
            await compute(lambda: time.sleep(0.05), cost=0.01)
            await compute(lambda: None, factor=1.0)
            return now() - began

        assert 0.045 <= run(main(), clock="wall") < 0.5


# -- the property: random programs against a plain sorted-schedule model ------------------------

MS = 1_000_000  # ns
Step = tuple[int, int | None]  # (sleep ms, timeout ms or None)
Program = tuple[list[list[Step]], list[tuple[int, int]]]  # task steps, (cancel at ms, task)

steps = st.tuples(st.integers(1, 6), st.one_of(st.none(), st.integers(1, 6)))
programs = st.integers(1, 5).flatmap(
    lambda n: st.tuples(
        st.lists(st.lists(steps, max_size=5), min_size=n, max_size=n),
        st.lists(st.tuples(st.integers(1, 20), st.integers(0, n - 1)), max_size=3),
    )
)


def model(program: Program) -> list[tuple[int, int, str]]:
    """What the loop must log: a heap of (ns, seq) timers, processed one instant at a time."""
    tasks, cancels = program
    seq = itertools.count()
    heap: list[tuple[int, int, str, int]] = []  # (ns, seq, kind, task)
    for at, target in cancels:
        heapq.heappush(heap, (at * MS, next(seq), "cancel", target))
    step_of = [0] * len(tasks)
    log: list[tuple[int, int, str]] = []
    waiting: set[int] = set()

    def start_step(i: int, t: int) -> None:
        if step_of[i] == len(tasks[i]):
            log.append((t, i, "done"))
            return
        sleep, limit = tasks[i][step_of[i]]
        if limit is not None:
            heapq.heappush(heap, (t + limit * MS, next(seq), "timeout", i))
        heapq.heappush(heap, (t + sleep * MS, next(seq), "sleep", i))
        waiting.add(i)

    for i in range(len(tasks)):
        start_step(i, 0)
    while heap:
        t = heap[0][0]
        woken: dict[int, str] = {}  # task -> how it wakes, in order of the first event
        while heap and heap[0][0] == t:
            _, _, kind, i = heapq.heappop(heap)
            if i not in waiting:
                continue
            if kind == "sleep" and i not in woken:
                woken[i] = "slept"
            elif kind == "timeout":
                woken[i] = "cancelled" if woken.get(i) == "cancelled" else "timeout"
            elif kind == "cancel":
                woken[i] = "cancelled"
        for i, how in woken.items():
            waiting.discard(i)
            heap = [entry for entry in heap if entry[3] != i or entry[2] == "cancel"]
            heapq.heapify(heap)
            log.append((t, i, how))
            if how != "cancelled":
                step_of[i] += 1
                start_step(i, t)
    return log


async def play(program: Program) -> list[tuple[int, int, str]]:
    """The same program on the loop: sleeps inside optional timeouts, cancels by timer."""
    tasks, cancels = program
    loop = asyncio.get_running_loop()
    assert isinstance(loop, VirtualEventLoop)
    log: list[tuple[int, int, str]] = []

    async def worker(i: int) -> None:
        try:
            for sleep, limit in tasks[i]:
                try:
                    async with asyncio.timeout(None if limit is None else limit / 1000):
                        await asyncio.sleep(sleep / 1000)
                except TimeoutError:
                    log.append((loop.time_ns(), i, "timeout"))
                else:
                    log.append((loop.time_ns(), i, "slept"))
        except asyncio.CancelledError:
            log.append((loop.time_ns(), i, "cancelled"))
            raise
        log.append((loop.time_ns(), i, "done"))

    running = [asyncio.create_task(worker(i)) for i in range(len(tasks))]
    for at, target in cancels:
        loop.call_later(at / 1000, running[target].cancel)
    await asyncio.gather(*running, return_exceptions=True)
    return log


class TestAgainstTheModel:
    @settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(programs)
    def test_random_programs_end_at_the_instants_and_in_the_order_the_model_predicts(
        self, program: Program
    ) -> None:
        """Sleeps, timeouts (which win ties) and cancellations: the whole trace is the model's."""
        assert on_virtual(play(program)) == model(program)

    def test_the_model_itself_on_a_known_program(self) -> None:
        """A hand-checked program: a tie goes to the timeout, a cancel interrupts a sleep."""
        program: Program = ([[(2, 2), (3, None)], [(5, None)]], [(4, 1)])
        expected = [(2 * MS, 0, "timeout"), (4 * MS, 1, "cancelled"), (5 * MS, 0, "slept")]
        expected.append((5 * MS, 0, "done"))
        assert model(program) == expected
        assert on_virtual(play(program)) == expected
