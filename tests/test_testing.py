"""The pytest plugin: the ``virtual_clock`` marker and the ``virtual_loop`` fixture."""

from __future__ import annotations

import asyncio

import pytest

from pacexec._clock import VirtualEventLoop

pytest_plugins = ["pytester"]


# Plugins the inner runs go without: looptime's (installed for the benchmark) breaks every
# fixture when pytest-asyncio is absent, so pyproject.toml disables it too; hypothesis's costs
# a second a run.
NOT_NEEDED = [f"-pno:looptime_{name}" for name in ("plugin", "chronometers", "timeproxies")]
NOT_NEEDED.append("-pno:hypothesispytest")


def run_inner(pytester: pytest.Pytester, source: str) -> pytest.RunResult:
    """Run a test file in a fresh pytest with ``--strict-markers``, the plugin auto-loaded."""
    pytester.makepyfile(source)
    return pytester.runpytest("--strict-markers", "-pno:cacheprovider", *NOT_NEEDED)


class TestMarker:
    def test_a_marked_async_test_runs_on_a_fresh_virtual_loop(
        self, pytester: pytest.Pytester
    ) -> None:
        """``@pytest.mark.virtual_clock`` runs an async test on a VirtualEventLoop, in no time."""
        result = run_inner(
            pytester,
            """
            import asyncio
            import pytest
            from pacexec._clock import VirtualEventLoop

            @pytest.mark.virtual_clock
            async def test_an_hour() -> None:
                loop = asyncio.get_running_loop()
                assert isinstance(loop, VirtualEventLoop)
                await asyncio.sleep(3600)
                assert loop.time() == 3600.0

            @pytest.mark.virtual_clock
            async def test_fresh_each_time() -> None:
                assert asyncio.get_running_loop().time() == 0.0
            """,
        )
        result.assert_outcomes(passed=2)

    def test_the_marker_passes_its_keywords_to_the_loop(self, pytester: pytest.Pytester) -> None:
        """``virtual_clock(start=..., max_idle_iterations=...)`` configures the loop."""
        result = run_inner(
            pytester,
            """
            import asyncio
            import pytest
            from pacexec import LivelockError

            @pytest.mark.virtual_clock(start=1_700_000_000.0)
            async def test_start() -> None:
                assert asyncio.get_running_loop().time() == 1_700_000_000.0

            @pytest.mark.virtual_clock(max_idle_iterations=10)
            async def test_limit() -> None:
                for _ in range(100):
                    await asyncio.sleep(0)
            """,
        )
        result.assert_outcomes(passed=1, failed=1)
        result.stdout.fnmatch_lines(["*LivelockError: livelock at t=0.0 s: 11 loop iterations*"])

    def test_failures_deadlocks_and_cleanup_behave_as_under_asyncio_runner(
        self, pytester: pytest.Pytester
    ) -> None:
        """Assertions fail the test, a deadlock names its tasks, leftover tasks are cancelled."""
        result = run_inner(
            pytester,
            """
            import asyncio
            import pytest

            CANCELLED = []

            @pytest.mark.virtual_clock
            async def test_fails() -> None:
                await asyncio.sleep(1)
                assert asyncio.get_running_loop().time() == 2.0

            @pytest.mark.virtual_clock
            async def test_deadlocks() -> None:
                await asyncio.Event().wait()

            @pytest.mark.virtual_clock
            async def test_leaves_a_task() -> None:
                async def forever() -> None:
                    try:
                        await asyncio.sleep(10**6)
                    except asyncio.CancelledError:
                        CANCELLED.append(True)
                        raise
                asyncio.create_task(forever())
                await asyncio.sleep(0)

            def test_the_leftover_was_cancelled() -> None:
                assert CANCELLED == [True]
            """,
        )
        result.assert_outcomes(passed=2, failed=2)
        result.stdout.fnmatch_lines(
            ["*assert 1.0 == 2.0*", "*DeadlockError: deadlock at t=0.0 s*", "*in test_deadlocks*"]
        )

    def test_marking_a_plain_function_is_a_usage_error(self, pytester: pytest.Pytester) -> None:
        """The marker is for ``async def`` tests; on a plain one it says to use the fixture."""
        result = run_inner(
            pytester,
            """
            import pytest

            @pytest.mark.virtual_clock
            def test_plain() -> None:
                pass
            """,
        )
        result.stdout.fnmatch_lines(["*is for async def tests*use the virtual_loop fixture*"])
        assert result.ret != 0

    def test_unmarked_async_tests_are_left_to_other_plugins(
        self, pytester: pytest.Pytester
    ) -> None:
        """Without the marker the plugin does nothing: pytest itself refuses the async test."""
        result = run_inner(
            pytester,
            """
            async def test_unmarked() -> None:
                pass
            """,
        )
        result.assert_outcomes(failed=1)
        result.stdout.fnmatch_lines(["*async def functions are not natively supported*"])

    def test_the_marker_is_registered_for_strict_markers(self, pytester: pytest.Pytester) -> None:
        """``pytest --markers`` lists ``virtual_clock``, so ``--strict-markers`` accepts it."""
        result = pytester.runpytest("--markers", *NOT_NEEDED)
        result.stdout.fnmatch_lines(["@pytest.mark.virtual_clock(start=0.0, *VirtualEventLoop"])


class TestFixture:
    def test_in_a_marked_test_the_fixture_is_the_running_loop(
        self, pytester: pytest.Pytester
    ) -> None:
        """In a marked test ``virtual_loop`` is the loop running it, built from the marker."""
        result = run_inner(
            pytester,
            """
            import asyncio
            import pytest

            @pytest.mark.virtual_clock(start=5.0)
            async def test_same(virtual_loop) -> None:
                assert virtual_loop is asyncio.get_running_loop()
                assert virtual_loop.time() == 5.0
            """,
        )
        result.assert_outcomes(passed=1)

    def test_in_a_plain_test_the_fixture_is_a_loop_to_drive(
        self, virtual_loop: VirtualEventLoop
    ) -> None:
        """Without the marker ``virtual_loop`` is a fresh loop to run coroutines on."""
        assert virtual_loop.run_until_complete(asyncio.sleep(5, "done")) == "done"
        assert virtual_loop.time() == 5.0

    def test_the_fixture_closes_its_loop(self, pytester: pytest.Pytester) -> None:
        """After the test the fixture's loop is closed, whether or not the test ran it."""
        result = run_inner(
            pytester,
            """
            import asyncio
            import pytest

            LOOPS = []

            def test_plain(virtual_loop) -> None:
                LOOPS.append(virtual_loop)

            @pytest.mark.virtual_clock
            async def test_marked(virtual_loop) -> None:
                LOOPS.append(virtual_loop)

            def test_closed() -> None:
                assert [loop.is_closed() for loop in LOOPS] == [True, True]
            """,
        )
        result.assert_outcomes(passed=3)


@pytest.mark.virtual_clock(start=100.0)
async def test_the_plugin_runs_this_very_file(virtual_loop: VirtualEventLoop) -> None:
    """Dogfood: this module's own marked test runs on the virtual clock."""
    await asyncio.sleep(0.5)
    assert asyncio.get_running_loop() is virtual_loop
    assert virtual_loop.time() == 100.5
