"""pytest support: run ``async def`` tests on pacexec's virtual clock.

The plugin comes with pacexec (the ``pytest11`` entry point ``pacexec``), so there is nothing
to configure. It adds a marker and a fixture::

    import asyncio

    import pytest

    from pacexec import VirtualEventLoop


    @pytest.mark.virtual_clock
    async def test_a_patrol_takes_an_hour() -> None:
        loop = asyncio.get_running_loop()
        await asyncio.sleep(3600)  # returns at once
        assert loop.time() == 3600.0


    @pytest.mark.virtual_clock(start=1_700_000_000.0, max_idle_iterations=10_000)
    async def test_from_an_epoch(virtual_loop: VirtualEventLoop) -> None:
        assert virtual_loop is asyncio.get_running_loop()
        assert virtual_loop.time() == 1_700_000_000.0


    def test_without_the_marker(virtual_loop: VirtualEventLoop) -> None:
        assert virtual_loop.run_until_complete(asyncio.sleep(5, "done")) == "done"
        assert virtual_loop.time() == 5.0

``@pytest.mark.virtual_clock`` (keyword arguments: those of :class:`~pacexec.VirtualEventLoop`)
runs an ``async def`` test on a fresh loop, as ``asyncio.Runner(loop_factory=...)`` would: at
the end it cancels the tasks left over, closes async generators and the default executor, and
closes the loop. A deadlock or livelock fails the test with its error.

The ``virtual_loop`` fixture is a fresh :class:`~pacexec.VirtualEventLoop`, built with the
marker's arguments when there is a marker; in a marked test it is the loop running the test.
It is closed after the test.

``async def`` tests without the marker are left alone, to pytest-asyncio or anyio if they are
installed; do not mark one test with both ``virtual_clock`` and ``asyncio``. Fixtures are
synchronous: do asynchronous set-up inside the test.

A planner that replays scripted reports, for testing a robot or a strategy's criteria without
the real planner: :class:`ScriptedPlanner` (one list of reports per planning episode; each
report's ``cycle_time`` passes on the clock before it is delivered), and :func:`cycle_report`
to write reports with defaults for what a test does not care about::

    import numpy as np
    import pytest

    from pacexec import Executive, SimulatedRobot, World
    from pacexec.testing import ScriptedPlanner, cycle_report


    @pytest.mark.virtual_clock
    async def test_an_empty_fss_commits_at_once() -> None:
        world = World()
        robot = SimulatedRobot(world, true_width=0.8, rng=np.random.default_rng(0))
        planner = ScriptedPlanner([[cycle_report(0, (), world.x_star, cycle_time=0.5)]])
        result = await Executive(world, robot, planner, "parallel").run()
        assert (result.outcome, result.route, result.mission_time) == ("normal", "gate", 33.5)
"""

from __future__ import annotations

import asyncio
import inspect
from collections.abc import Iterator

import pytest

from ._clock import VirtualEventLoop
from ._planning import ScriptedEpisode, ScriptedPlanner, cycle_report

__all__ = ["MARKER", "ScriptedEpisode", "ScriptedPlanner", "cycle_report", "virtual_loop"]

MARKER = "virtual_clock"
"""The name of the marker that runs an ``async def`` test on a fresh virtual loop."""


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line(
        "markers",
        f"{MARKER}(start=0.0, max_idle_iterations=1000000): run this async def test on a fresh"
        " pacexec VirtualEventLoop",
    )


def _new_loop(node: pytest.Item) -> VirtualEventLoop:
    marker = node.get_closest_marker(MARKER)
    if marker is None:
        return VirtualEventLoop()
    if marker.args:
        raise pytest.UsageError(
            f"{node.nodeid}: @pytest.mark.{MARKER} takes keyword arguments only (start=...,"
            f" max_idle_iterations=...), got positional {marker.args!r}"
        )
    return VirtualEventLoop(**marker.kwargs)


@pytest.fixture
def virtual_loop(request: pytest.FixtureRequest) -> Iterator[VirtualEventLoop]:
    """A fresh :class:`~pacexec.VirtualEventLoop`; in a marked test, the one running it."""
    loop = _new_loop(request.node)
    try:
        yield loop
    finally:
        loop.close()


@pytest.hookimpl(tryfirst=True)
def pytest_pyfunc_call(pyfuncitem: pytest.Function) -> bool | None:
    if pyfuncitem.get_closest_marker(MARKER) is None:
        return None
    function = pyfuncitem.obj
    if not inspect.iscoroutinefunction(function):
        raise pytest.UsageError(
            f"{pyfuncitem.nodeid}: @pytest.mark.{MARKER} is for async def tests, but"
            f" {function.__name__} is a plain function; use the virtual_loop fixture instead"
        )
    arguments = {name: pyfuncitem.funcargs[name] for name in pyfuncitem._fixtureinfo.argnames}
    loop = arguments.get("virtual_loop")
    if not isinstance(loop, VirtualEventLoop):
        loop = _new_loop(pyfuncitem)
    with asyncio.Runner(loop_factory=lambda: loop) as runner:
        runner.run(function(**arguments))
    return True
