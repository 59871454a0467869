"""A user's tests of their own code, on pacexec's virtual clock.

The code under test is the application of ``robot_app.py``: its commitment criterion, and its
mission with telemetry and a watchdog. pacexec's pytest plugin (installed with pacexec, nothing
to configure) runs each ``@pytest.mark.virtual_clock`` test on a fresh virtual loop, so minutes
of robot time take milliseconds and come out the same every run; :mod:`pacexec.testing`'s
scripted planner says exactly what each planning cycle reports.

Run them::

    python -m pytest examples/test_my_robot.py
"""

from __future__ import annotations

import asyncio

import numpy as np
import pytest
from robot_app import MAX_CYCLES, PLANNER, STRATEGY, WORLD, application, patient

import pacexec
from pacexec.testing import ScriptedPlanner, cycle_report


def robot() -> pacexec.SimulatedRobot:
    return pacexec.SimulatedRobot(WORLD, true_width=0.9, rng=np.random.default_rng(0))


class TestPatience:
    """The application's commitment criterion."""

    def test_it_commits_after_max_cycles_however_promising_planning_looks(self) -> None:
        # Case 2-a every cycle: the paper's criterion would let planning go on.
        view = pacexec.assess(
            cycle_report(MAX_CYCLES - 1, (0.5, 0.75), 1.0, c_exp_next=1.0), 0.0, WORLD
        )

        assert pacexec.paper_commitment(view) == pacexec.Verdict(False, "2-a")
        assert patient(view) == pacexec.Verdict(True, "after 3 cycles")

    @pytest.mark.virtual_clock
    async def test_a_mission_with_it_plans_three_cycles_at_most(self) -> None:
        script = [
            cycle_report(n, (0.5, 0.75), 1.0, c_exp_next=1.0, cycle_time=0.1) for n in range(9)
        ]
        planner = ScriptedPlanner([script])

        result = await pacexec.Executive(WORLD, robot(), planner, STRATEGY).run()

        assert [c.case for c in result.cycle_log] == ["2-a", "2-a", "after 3 cycles"]
        assert (result.outcome, result.route) == ("normal", "gate")
        assert planner.episodes[0].closed

    @pytest.mark.virtual_clock
    async def test_virtual_time_jumps(self) -> None:
        loop = asyncio.get_running_loop()
        planner = ScriptedPlanner([[cycle_report(0, (), 1.0, cycle_time=3600.0)]])

        result = await pacexec.Executive(WORLD, robot(), planner, STRATEGY).run()

        # An hour of planning, then 0.25 s to x*, 0.05 s observing, 0.275 s through the gate.
        assert loop.time() == result.mission_time == pytest.approx(3600.575)


class TestApplication:
    """The whole application, telemetry and watchdog included, in virtual time."""

    @pytest.mark.virtual_clock
    async def test_it_finishes_the_mission_and_stops_its_other_tasks(self) -> None:
        report = await application(budget=10.0, period=0.05)

        assert (report.result.outcome, report.result.route) == ("normal", "gate")
        assert asyncio.all_tasks() == {asyncio.current_task()}
        assert report.samples[0] == (0.0, WORLD.x0)
        assert report.samples[-1][1] == pytest.approx(report.result.position, abs=0.1)

    @pytest.mark.virtual_clock
    async def test_the_watchdog_cancels_an_overrunning_mission_and_the_robot_stops(self) -> None:
        report = await application(budget=0.5, period=0.05)

        assert report.result.outcome == "cancelled"
        assert report.result.cause == "watchdog: the mission overran its budget of 0.5 s"
        assert [e["event"] for e in report.events[-2:]] == ["stop", "end"]
        assert report.events[-2]["reason"] == "cancelled"
        assert report.result.mission_time == 0.5

    def test_it_runs_the_same_way_every_time(self, virtual_loop: pacexec.VirtualEventLoop) -> None:
        first = virtual_loop.run_until_complete(application(budget=10.0, period=0.05))
        again = pacexec.run(application(budget=10.0, period=0.05))

        assert first.events == again.events
        assert first.samples == again.samples

    @pytest.mark.virtual_clock
    async def test_a_camera_that_fails_twice_is_tried_again(self) -> None:
        plan = pacexec.FaultPlan(rules=(pacexec.FaultRule(call="observe", nth=1, times=2),))
        flaky = pacexec.FaultyRobot(robot(), plan)
        planner = pacexec.AnytimePlanner(WORLD, settings=PLANNER)

        result = await pacexec.Executive(WORLD, flaky, planner, STRATEGY).run()

        assert (result.outcome, result.route) == ("normal", "gate")
        assert [(i.call, i.n) for i in flaky.injections] == [("observe", 1), ("observe", 2)]
