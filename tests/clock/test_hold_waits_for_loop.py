"""Outside work and the clock: a job that waits for the loop lets time move; a stuck one is named.

An executor job holds virtual time while it works. Once it has handed the loop a callback
(``call_soon_threadsafe``, so ``run_coroutine_threadsafe``) and blocks waiting, it works on
nothing: time moves until the loop's answer wakes it. A job that waits on something the loop
cannot give still ends in a DeadlockError naming it. Ctrl-C during a long :func:`compute` on
the virtual clock raises KeyboardInterrupt inside the computation, not after it.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import queue
import signal
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from pacexec import DeadlockError, VirtualEventLoop, compute, run

HERE = Path(__file__).name
Log = list[tuple[float, str]]


def on_loop(main: Callable[[], Any], **kwargs: Any) -> tuple[Any, float]:
    """Run ``main()`` on a fresh virtual loop; its result and the final virtual time."""
    loop = VirtualEventLoop(**kwargs)
    try:
        result = loop.run_until_complete(main())
        loop.run_until_complete(loop.shutdown_default_executor())
        return result, loop.time()
    finally:
        loop.close()


class TestAJobThatWaitsForTheLoop:
    """Time moves while an executor job is blocked waiting for the loop's answer."""

    def test_run_coroutine_threadsafe_result_from_an_executor_job(self) -> None:
        async def add(a: int, b: int) -> int:
            await asyncio.sleep(0.05)
            return a + b

        def job(loop: asyncio.AbstractEventLoop) -> int:
            return asyncio.run_coroutine_threadsafe(add(1, 2), loop).result()

        async def main() -> int:
            loop = asyncio.get_running_loop()
            return await loop.run_in_executor(None, job, loop)

        began = time.perf_counter()
        assert on_loop(main, hold_timeout=5.0) == (3, 0.05)
        assert time.perf_counter() - began < 2.0  # not a hold_timeout

    def test_an_exception_and_a_cancellation_come_back_through_the_job(self) -> None:
        async def fail() -> None:
            await asyncio.sleep(1.0)
            raise RuntimeError("Fail!")

        async def cancel_itself() -> None:
            await asyncio.sleep(2.0)
            task = asyncio.current_task()
            assert task is not None
            task.cancel()
            await asyncio.sleep(0)

        def job(loop: asyncio.AbstractEventLoop, make: Callable[[], Any]) -> None:
            asyncio.run_coroutine_threadsafe(make(), loop).result()

        async def main() -> list[str]:
            loop = asyncio.get_running_loop()
            outcomes = []
            for make in (fail, cancel_itself):
                try:
                    await loop.run_in_executor(None, job, loop, make)
                except (RuntimeError, asyncio.CancelledError) as error:
                    outcomes.append(f"{type(error).__name__} at t={loop.time()}")
            return outcomes

        outcomes, final = on_loop(main, hold_timeout=5.0)
        assert outcomes == ["RuntimeError at t=1.0", "CancelledError at t=3.0"]
        assert final == 3.0

    def test_a_job_waiting_on_an_answer_it_asked_for_with_call_soon_threadsafe(self) -> None:
        """The answer comes from a task that sleeps first; the job gets it at that instant."""
        answers: queue.Queue[float] = queue.Queue()

        async def answer_later() -> None:
            await asyncio.sleep(2.5)
            answers.put(asyncio.get_running_loop().time())

        def job(loop: asyncio.AbstractEventLoop) -> float:
            loop.call_soon_threadsafe(loop.create_task, answer_later())
            return answers.get()

        async def main() -> float:
            loop = asyncio.get_running_loop()
            return await loop.run_in_executor(None, job, loop)

        assert on_loop(main, hold_timeout=5.0) == (2.5, 2.5)

    def test_while_the_job_works_time_stands_still(self) -> None:
        """Busy work (here a real sleep) after a call back still holds time: it is not waiting."""
        log: Log = []

        def job(loop: asyncio.AbstractEventLoop) -> None:
            loop.call_soon_threadsafe(log.append, (loop.time(), "job asked"))
            time.sleep(0.05)  # works: no lock, event or future is waited on
            loop.call_soon_threadsafe(log.append, (loop.time(), "job done"))

        async def ticker() -> None:
            await asyncio.sleep(0.001)
            log.append((asyncio.get_running_loop().time(), "tick"))

        async def main() -> None:
            loop = asyncio.get_running_loop()
            tick = asyncio.create_task(ticker())
            await loop.run_in_executor(None, job, loop)
            await tick

        on_loop(main, hold_timeout=5.0)
        assert log == [(0.0, "job asked"), (0.0, "job done"), (0.001, "tick")]

    def test_the_instants_are_the_same_every_run(self) -> None:
        """Jobs waiting for the loop, beside tasks and timers: one order, one set of instants."""

        def one_run() -> Log:
            log: Log = []

            async def step(name: str, delay: float) -> str:
                await asyncio.sleep(delay)
                log.append((asyncio.get_running_loop().time(), name))
                return name

            def job(loop: asyncio.AbstractEventLoop, name: str) -> None:
                for i in range(3):
                    asyncio.run_coroutine_threadsafe(step(f"{name}{i}", 0.3), loop).result()

            async def main() -> None:
                loop = asyncio.get_running_loop()
                jobs = [loop.run_in_executor(None, job, loop, name) for name in "ab"]
                await asyncio.gather(*jobs, step("task", 0.5), step("late task", 2.0))

            on_loop(main, hold_timeout=5.0)
            return log

        first = one_run()
        assert [when for when, _ in first] == sorted(when for when, _ in first)
        assert {name for _, name in first} == {
            "a0",
            "a1",
            "a2",
            "b0",
            "b1",
            "b2",
            "task",
            "late task",
        }
        assert max(when for when, _ in first) == 2.0
        for _ in range(3):
            again = one_run()
            assert sorted(again) == sorted(first)

    def test_a_job_given_to_another_executor_is_given_as_it_is(self) -> None:
        """Only thread pools get the job wrapped (a process pool pickles what it runs)."""
        given: list[object] = []

        class Recording(concurrent.futures.Executor):
            def submit(
                self, fn: Any, /, *args: Any, **kwargs: Any
            ) -> concurrent.futures.Future[Any]:
                given.append(fn)
                future: concurrent.futures.Future[Any] = concurrent.futures.Future()
                future.set_result(fn(*args, **kwargs))
                return future

        def job() -> str:
            return "done"

        async def main() -> str:
            return await asyncio.get_running_loop().run_in_executor(Recording(), job)

        assert on_loop(main) == ("done", 0.0)
        assert given == [job]


class TestAHoldThatWaitsOnNothingTheLoopCanGive:
    """A DeadlockError names the holder and where it waits."""

    def test_a_job_waiting_for_a_coroutine_that_waits_for_ever_is_a_deadlock_at_once(self) -> None:
        never: list[asyncio.Future[None]] = []

        async def stuck() -> None:
            never.append(asyncio.get_running_loop().create_future())
            await never[0]

        def job(loop: asyncio.AbstractEventLoop) -> None:
            asyncio.run_coroutine_threadsafe(stuck(), loop).result()

        async def main() -> None:
            loop = asyncio.get_running_loop()
            await loop.run_in_executor(None, job, loop)

        loop = VirtualEventLoop(hold_timeout=30.0)
        began = time.perf_counter()
        with pytest.raises(DeadlockError) as caught:
            loop.run_until_complete(main())
        assert time.perf_counter() - began < 5.0  # at once, not after hold_timeout
        message = str(caught.value)
        assert message.startswith(
            "deadlock at t=0.0 s: outside work waits for this loop, which has nothing left to run"
            " (no callback is ready, no timer is pending): the executor job TestAHoldThatWaitsOn"
            "NothingTheLoopCanGive.test_a_job_waiting_for_a_coroutine_that_waits_for_ever_is_a_"
            "deadlock_at_once.<locals>.job() started at "
        )
        assert f"{HERE}:" in message
        assert "in job" in message  # where the job waits
        assert "in stuck" in message  # the waiting tasks
        assert "in main" in message
        never[0].set_result(None)  # let the job's thread go, so the loop can close
        loop.run_until_complete(loop.shutdown_default_executor())
        loop.close()

    def test_a_job_waiting_on_an_event_nobody_sets_is_named_after_the_hold_timeout(self) -> None:
        release = threading.Event()

        def job() -> None:
            release.wait()  # it never handed the loop anything: it waits for someone else

        async def main() -> None:
            await asyncio.get_running_loop().run_in_executor(None, job)

        loop = VirtualEventLoop(hold_timeout=0.2)
        began = time.perf_counter()
        with pytest.raises(DeadlockError) as caught:
            loop.run_until_complete(asyncio.wait_for(main(), 5.0))
        elapsed = time.perf_counter() - began
        release.set()
        loop.run_until_complete(loop.shutdown_default_executor())
        loop.close()

        message = str(caught.value)
        assert 0.2 <= elapsed < 2.0
        assert message.startswith(
            "outside work held time at t=0.0 s for 0.2 s of real time without calling back: the"
            " executor job TestAHoldThatWaitsOnNothingTheLoopCanGive.test_a_job_waiting_on_an_"
            "event_nobody_sets_is_named_after_the_hold_timeout.<locals>.job() started at "
        )
        assert f"{HERE}:" in message
        assert ", now at " in message
        assert "in job" in message
        assert "Waiting: 2 task(s), 1 timer(s)" in message  # main and wait_for's; its timeout

    def test_run_takes_the_hold_timeout_too(self) -> None:
        """``run(hold_timeout=...)`` configures the same limit (the wall clock refuses it)."""

        def stall() -> None:
            time.sleep(1.0)  # outside work that calls back too late

        async def main() -> None:
            await asyncio.get_running_loop().run_in_executor(None, stall)

        began = time.perf_counter()
        with pytest.raises(DeadlockError, match=r"for 0\.1 s of real time without calling back"):
            run(main(), hold_timeout=0.1)
        assert time.perf_counter() - began < 1.0 + 1.0  # the executor joins the sleeping job

        with pytest.raises(ValueError, match="apply to clock='virtual' only"):
            run(main(), clock="wall", hold_timeout=0.1)

    def test_a_hold_names_the_line_that_made_it(self) -> None:
        loop = VirtualEventLoop(hold_timeout=0.05)
        token = loop.hold()
        with pytest.raises(DeadlockError, match=rf"without calling back: a hold made at .*{HERE}:"):
            loop.run_until_complete(asyncio.sleep(1.0))
        token.release()
        loop.close()

    def test_work_that_calls_back_in_time_is_not_disturbed(self) -> None:
        def slow() -> str:
            time.sleep(0.1)
            return "done"

        async def main() -> str:
            return await asyncio.get_running_loop().run_in_executor(None, slow)

        assert on_loop(main, hold_timeout=1.0) == ("done", 0.0)

    @pytest.mark.parametrize("timeout", [0.0, -1.0, float("inf"), float("nan")])
    def test_a_hold_timeout_must_be_positive_and_finite(self, timeout: float) -> None:
        with pytest.raises(ValueError, match="hold_timeout must be positive and finite or None"):
            VirtualEventLoop(hold_timeout=timeout)


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
class TestCtrlCDuringInlineCompute:
    """Ctrl-C interrupts a long computation on the virtual clock within a fraction of a second."""

    def test_keyboard_interrupt_comes_out_of_the_computation_at_once(self) -> None:
        stop = threading.Event()

        def busy() -> None:  # a long planner cycle, in Python bytecode
            while not stop.is_set():
                sum(range(1000))

        async def main() -> None:
            await compute(busy, cost=1.0)

        threading.Timer(0.2, signal.raise_signal, (signal.SIGINT,)).start()
        guard = threading.Timer(10.0, stop.set)  # the old behaviour: wait for the cycle
        guard.start()
        began = time.perf_counter()
        with pytest.raises(KeyboardInterrupt):
            run(main())
        guard.cancel()
        assert time.perf_counter() - began < 1.2
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
