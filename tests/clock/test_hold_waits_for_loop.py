"""Outside work that waits for the loop is diagnosed, and Ctrl-C stops inline work at once.

A job that holds virtual time (an executor job) and waits for the loop itself can never finish:
time stands still while it holds, and the coroutine it waits for sleeps. The loop says so after
``hold_timeout`` real seconds instead of hanging. Ctrl-C during a long :func:`compute` on the
virtual clock raises KeyboardInterrupt inside the computation, not after it.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import signal
import sys
import threading
import time
from pathlib import Path

import pytest

from pacexec import DeadlockError, VirtualEventLoop, compute, run

HERE = Path(__file__).name


class TestAHoldThatWaitsForTheLoop:
    """A silent hold ends in a DeadlockError naming the holder and what waits."""

    def test_run_coroutine_threadsafe_from_an_executor_job_is_diagnosed(self) -> None:
        waiting: list[concurrent.futures.Future[None]] = []

        async def nap() -> None:
            await asyncio.sleep(1.0)

        def job(loop: asyncio.AbstractEventLoop) -> None:
            waiting.append(asyncio.run_coroutine_threadsafe(nap(), loop))
            waiting[0].result()

        async def main() -> None:
            loop = asyncio.get_running_loop()
            await loop.run_in_executor(None, job, loop)

        loop = VirtualEventLoop(hold_timeout=0.2)
        began = time.perf_counter()
        with pytest.raises(DeadlockError) as caught:
            loop.run_until_complete(main())
        elapsed = time.perf_counter() - began
        waiting[0].cancel()  # let the job's thread go, so the loop can close
        loop.run_until_complete(loop.shutdown_default_executor())
        loop.close()

        message = str(caught.value)
        assert 0.2 <= elapsed < 2.0
        assert message.startswith(
            "outside work held time at t=0.0 s for 0.2 s of real time without calling back: the"
            " executor job TestAHoldThatWaitsForTheLoop.test_run_coroutine_threadsafe_from_an_"
            "executor_job_is_diagnosed.<locals>.job() started at "
        )
        assert f"{HERE}:" in message
        assert "run_coroutine_threadsafe(coro, loop).result()" in message

        assert "Waiting: 2 task(s), 1 timer(s)" in message
        assert "in nap" in message
        assert "in main" in message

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

        loop = VirtualEventLoop(hold_timeout=1.0)
        assert loop.run_until_complete(main()) == "done"
        loop.run_until_complete(loop.shutdown_default_executor())
        loop.close()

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
