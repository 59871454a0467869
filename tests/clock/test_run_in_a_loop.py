"""``pacexec.run()`` inside a running loop: one clear error, as ``asyncio.run`` gives."""

from __future__ import annotations

import asyncio
import gc
import warnings

import pytest

import pacexec


async def answer() -> int:
    return 42


class TestRunInsideARunningLoop:
    @pytest.mark.parametrize("clock", ["virtual", "wall"])
    def test_it_raises_one_runtime_error_that_says_to_await_instead(self, clock: str) -> None:
        async def outer() -> BaseException:
            with pytest.raises(RuntimeError) as caught:
                pacexec.run(answer(), clock=clock)  # type: ignore[arg-type]
            return caught.value

        error = pacexec.run(outer())

        assert str(error) == (
            "pacexec.run() cannot be called from a running event loop; await the coroutine "
            "there instead"
        )
        assert (error.__cause__, error.__context__) == (None, None)

    def test_the_coroutine_is_closed_so_nothing_warns_it_was_never_awaited(self) -> None:
        async def outer() -> None:
            with pytest.raises(RuntimeError):
                pacexec.run(answer())

        with warnings.catch_warnings():
            warnings.simplefilter("error")
            asyncio.run(outer())
            gc.collect()

    def test_outside_a_loop_it_still_runs(self) -> None:
        assert pacexec.run(answer()) == 42
