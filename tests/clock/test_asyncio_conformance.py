"""What CPython's own asyncio tests ask of a loop, and the settings a loop is refused.

``benchmarks/cpython_asyncio.py`` runs CPython's ``test.test_asyncio`` modules on the virtual
loop; each case here pins one thing they found, in a form that runs in a second. Bad settings
(``start=nan`` and the like) are refused before anything is built, so nothing half-made is left
to warn later, and ``run()`` closes the coroutine it will not run.
"""

from __future__ import annotations

import asyncio
import gc
import inspect
import math
import sys
import warnings
from collections.abc import Iterator
from typing import Any

import pytest

from pacexec import VirtualEventLoop, run

BAD_STARTS = [math.nan, math.inf, -math.inf]
# What asyncio.sleep schedules; typeshed leaves it out.
SET_RESULT_UNLESS_CANCELLED = asyncio.futures._set_result_unless_cancelled  # type: ignore[attr-defined]


@pytest.fixture
def unraisable() -> Iterator[list[str]]:
    """What ``__del__`` methods and finalisers raised meanwhile (``sys.unraisablehook``)."""
    seen: list[str] = []
    previous = sys.unraisablehook
    sys.unraisablehook = lambda info: seen.append(f"{info.exc_type.__name__}: {info.object!r}")
    try:
        yield seen
    finally:
        gc.collect()
        sys.unraisablehook = previous


class TestRunOnceIsOneIteration:
    """``loop._run_once()`` is asyncio's single iteration, which tests and tools call directly."""

    def test_a_direct_call_runs_what_is_ready_once_and_returns(self) -> None:
        loop = VirtualEventLoop()
        log: list[str] = []

        async def waits(future: asyncio.Future[None]) -> None:
            log.append("started")
            await future
            log.append("resumed")

        future = loop.create_future()
        task = loop.create_task(waits(future))
        loop._run_once()
        assert log == ["started"]
        assert len(loop._ready) == 0  # the task waits for the future: nothing else ran
        future.set_result(None)
        loop._run_once()
        assert log == ["started", "resumed"]
        assert task.done()
        loop.close()

    def test_a_direct_call_with_only_a_timer_jumps_to_it_and_runs_it(self) -> None:
        loop = VirtualEventLoop()
        ran: list[float] = []
        loop.call_later(2.0, lambda: ran.append(loop.time()))
        loop._run_once()
        assert ran == [2.0]
        loop.close()

    def test_a_task_destroyed_while_pending_is_reported_as_in_asyncio(self) -> None:
        """CPython's test_log_destroyed_pending_task: run the task once, then drop it."""
        loop = VirtualEventLoop()
        seen: list[dict[str, Any]] = []
        loop.set_exception_handler(lambda _loop, context: seen.append(context))

        async def kill_me(future: asyncio.Future[None]) -> None:
            await future

        task: asyncio.Task[None] | None = loop.create_task(kill_me(loop.create_future()))
        loop._run_once()
        task = None  # noqa: F841  # the only reference left is the future's callback
        gc.collect()
        assert [context["message"] for context in seen] == ["Task was destroyed but it is pending!"]
        loop.close()

    def test_run_forever_still_runs_iterations_inline_until_stop(self) -> None:
        loop = VirtualEventLoop()
        loop.call_later(3.0, loop.stop)
        loop.run_forever()
        assert loop.time() == 3.0
        assert not loop._inline
        loop.close()


class TestAdvanceTime:
    """``advance_time(seconds)``, the method of CPython's test loop its tests call."""

    def test_the_clock_jumps_and_the_timers_passed_run_next_in_order_at_the_new_time(self) -> None:
        loop = VirtualEventLoop()
        ran: list[tuple[str, float]] = []

        def mark(name: str) -> None:
            ran.append((name, loop.time()))

        for name, delay in (("b", 2.0), ("a", 1.0), ("c", 2.0), ("late", 20.0)):
            loop.call_later(delay, mark, name)
        loop.advance_time(10.0)
        assert loop.time() == 10.0
        loop.advance_time(0.0)
        loop.advance_time(-5.0)  # never backwards
        assert loop.time() == 10.0
        loop.run_until_complete(asyncio.sleep(0))
        assert ran == [("a", 10.0), ("b", 10.0), ("c", 10.0)]
        loop.run_until_complete(asyncio.sleep(15.0))
        assert ran[-1] == ("late", 20.0)
        assert loop.time() == 25.0
        loop.close()


class TestAsleepTimerRunsLikeAsyncioS:
    """asyncio.sleep's timer runs without a context of its own, with the same outcomes."""

    def test_a_cancelled_future_is_left_alone(self) -> None:
        loop = VirtualEventLoop()
        future = loop.create_future()
        asyncio_sleep_timer = loop.call_later(1.0, SET_RESULT_UNLESS_CANCELLED, future, "x")
        future.cancel()
        loop.run_until_complete(asyncio.sleep(2.0))
        assert future.cancelled()
        assert not asyncio_sleep_timer.cancelled()
        loop.close()

    def test_a_future_already_done_goes_to_the_exception_handler_with_its_timer(self) -> None:
        loop = VirtualEventLoop()
        seen: list[dict[str, Any]] = []
        loop.set_exception_handler(lambda _loop, context: seen.append(context))
        future = loop.create_future()
        timer = loop.call_later(1.0, SET_RESULT_UNLESS_CANCELLED, future, "x")
        future.set_result("first")
        loop.run_until_complete(asyncio.sleep(2.0))
        assert future.result() == "first"
        assert [type(context["exception"]) for context in seen] == [asyncio.InvalidStateError]
        assert seen[0]["handle"] is timer
        loop.close()


class TestHandles:
    def test_timers_tell_their_instant_and_compare_like_asyncio_s(self) -> None:
        loop = VirtualEventLoop(start=1.0)
        early = loop.call_later(0.25, print)
        late = loop.call_at(3.0, print)
        never = loop.call_later(math.inf, print)
        assert (early.when(), late.when(), never.when()) == (1.25, 3.0, math.inf)
        assert early < late < never
        assert isinstance(early, asyncio.TimerHandle)
        assert isinstance(early, asyncio.Handle)
        for handle in (early, late, never):
            handle.cancel()
            assert handle.cancelled()
        loop.close()

    def test_a_subclass_that_makes_its_own_futures_is_asked_for_them(self) -> None:
        made: list[asyncio.Future[Any]] = []

        class Counting(VirtualEventLoop):
            def create_future(self) -> asyncio.Future[Any]:
                made.append(super().create_future())
                return made[-1]

        loop = Counting()
        loop.run_until_complete(asyncio.sleep(1.0))
        assert len(made) == 1
        loop.close()

    def test_a_closed_loop_still_makes_futures_and_holds_no_cycle_to_itself(self) -> None:
        loop = VirtualEventLoop()
        loop.close()
        assert "create_future" not in vars(loop)
        assert loop.create_future().get_loop() is loop


class TestBadSettings:
    @pytest.mark.parametrize("start", BAD_STARTS)
    def test_a_start_that_is_not_finite_is_refused_and_leaves_nothing_to_warn(
        self, start: float, unraisable: list[str]
    ) -> None:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # an unclosed loop's ResourceWarning would raise
            with pytest.raises(ValueError, match=f"start must be finite, got {start!r}"):
                VirtualEventLoop(start=start)
            gc.collect()
        assert unraisable == []

    @pytest.mark.parametrize("start", ["0", None, True])
    def test_a_start_that_is_not_a_number_is_refused(
        self, start: Any, unraisable: list[str]
    ) -> None:
        with pytest.raises(TypeError, match="start must be a number of seconds"):
            VirtualEventLoop(start=start)
        gc.collect()
        assert unraisable == []

    @pytest.mark.parametrize(
        ("settings", "error"),
        [
            ({"max_idle_iterations": 0}, ValueError),
            ({"max_idle_iterations": 2.5}, TypeError),
            ({"hold_timeout": math.nan}, ValueError),
        ],
    )
    def test_other_bad_settings_leave_nothing_to_warn_either(
        self, settings: dict[str, Any], error: type[Exception], unraisable: list[str]
    ) -> None:
        with pytest.raises(error):
            VirtualEventLoop(**settings)
        gc.collect()
        assert unraisable == []

    @pytest.mark.parametrize("start", BAD_STARTS)
    def test_run_refuses_the_start_and_closes_the_coroutine(
        self, start: float, unraisable: list[str]
    ) -> None:
        async def main() -> None:
            pytest.fail("must not run")

        coroutine = main()
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # "coroutine ... was never awaited" would raise
            with pytest.raises(ValueError, match="start must be finite"):
                run(coroutine, start=start)
            gc.collect()
        assert inspect.getcoroutinestate(coroutine) == inspect.CORO_CLOSED  # closed
        assert unraisable == []

    def test_run_closes_a_coroutine_its_loop_factory_never_started(
        self, monkeypatch: pytest.MonkeyPatch, unraisable: list[str]
    ) -> None:
        """Whatever stops the loop from being made, the coroutine does not warn later."""

        def broken(*_args: object, **_kwargs: object) -> VirtualEventLoop:
            raise OSError("no loop today")

        monkeypatch.setattr(sys.modules["pacexec._clock.run"], "VirtualEventLoop", broken)

        async def main() -> None:
            pytest.fail("must not run")

        coroutine = main()
        with pytest.raises(OSError, match="no loop today"):
            run(coroutine)
        assert inspect.getcoroutinestate(coroutine) == inspect.CORO_CLOSED
        gc.collect()
        assert unraisable == []
