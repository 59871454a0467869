"""Faults: each ends in the outcome the Executive documents, the robot stopped, the cause traced.

Every mission here runs on the virtual clock in the default world (v_max 0.5 m/s, t_obs 2 s,
x* 10, gate 10.5, l_after 5) with a scripted planner, and faults injected by
:class:`~pacexec.FaultyRobot` (or a robot written for the test).
"""

from __future__ import annotations

import asyncio
import contextlib
import signal
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from pacexec import (
    CycleReport,
    Executive,
    FaultPlan,
    FaultRule,
    FaultyRobot,
    InjectedFault,
    MissionResult,
    Planner,
    Robot,
    Scenario,
    SimulatedRobot,
    Trace,
    World,
    read_trace,
    run,
)
from pacexec._edges import mission
from pacexec._edges.cli import main
from pacexec._edges.trace import MemorySink
from pacexec.testing import ScriptedPlanner, cycle_report
from tests.support import E

# The model page's world with the paper's forced look: every mission looks, so every camera
# fault is met (with the hallway allowed, World() at p 0.4 never looks: docs/model.md section 10).
WORLD = World(detour_now=False)
ROOT = Path(__file__).resolve().parents[2]
TINY = ROOT / "scenarios" / "tiny.yaml"

# Commit at once to observe at 4 m (an FSS of FP*'s first point only).
AT_4 = [[cycle_report(0, (4.0,), 4.0)]]
# Commit at once to observe at x*.
AT_X_STAR = [[cycle_report(0, (), 10.0)]]
# Case 1 twice: the robot drives towards 4 m, then 6 m, while the planner goes on.
MOVING = [
    [
        cycle_report(0, (4.0, 6.0), 10.0, c_exp_next=1.0),
        cycle_report(1, (6.0,), 10.0, c_exp_next=1.0),
        cycle_report(2, (10.0,), 10.0),
    ]
]


@dataclass
class Flight:
    """What one mission left behind."""

    result: MissionResult
    events: list[dict[str, Any]]
    robot: SimulatedRobot
    planner: ScriptedPlanner


def simulated(true_width: float = 0.8) -> SimulatedRobot:
    return SimulatedRobot(WORLD, true_width=true_width, rng=np.random.default_rng(0))


def fly(
    scripts: list[list[CycleReport]],
    *rules: FaultRule,
    robot: Robot | None = None,
    planner: Planner | None = None,
    **settings: Any,
) -> Flight:
    """Run a mission on the virtual clock, the robot wrapped in a FaultyRobot with ``rules``."""
    sim = simulated()
    scripted = ScriptedPlanner(scripts)
    trace = Trace.in_memory()
    faulty = FaultyRobot(sim if robot is None else robot, FaultPlan(rules=rules))

    async def mission() -> MissionResult:
        executive = Executive(
            WORLD, faulty, scripted if planner is None else planner, "parallel", trace=trace,
            **settings,
        )  # fmt: skip
        return await executive.run()

    result = run(mission())
    assert isinstance(trace.sink, MemorySink)
    return Flight(result, trace.sink.events, sim, scripted)


def kinds(events: Sequence[dict[str, Any]]) -> list[str]:
    return [e["event"] for e in events]


def tail(events: Sequence[dict[str, Any]], n: int = 2) -> list[tuple[Any, ...]]:
    """The last ``n`` events as (event, t, reason or outcome)."""
    return [(e["event"], e["t"], e.get("reason") or e.get("outcome")) for e in events[-n:]]


class TestMotionFaults:
    """A motion call that raises or never answers: fault, robot stopped, cause traced."""

    @pytest.mark.parametrize(
        ("call", "effect", "cause"),
        [
            ("move_to", "raise", "MotionError: robot.move_to() raised InjectedFault: injected "
             "fault: move_to() call 2"),
            ("move_to", "hang", "MotionError: robot.move_to() did not answer within 3 s"),
            ("position", "raise", "MotionError: robot.position() raised InjectedFault: injected "
             "fault: position() call 2"),
            ("position", "hang", "MotionError: robot.position() did not answer within 3 s"),
            ("arrived", "raise", "MotionError: robot.arrived() raised InjectedFault: injected "
             "fault: arrived() call 2"),
        ],
    )  # fmt: skip
    def test_the_second_call_failing_mid_mission_is_a_fault_and_the_robot_stops(
        self, call: str, effect: str, cause: str
    ) -> None:
        rule = FaultRule(call=call, nth=2, effect=effect)
        flight = fly(MOVING, rule, call_timeout=3.0)

        assert (flight.result.outcome, flight.result.cause) == ("fault", cause)
        assert kinds(flight.events)[-2:] == ["stop", "end"]
        assert flight.events[-2]["reason"] == "fault"
        assert flight.events[-1]["cause"] == cause

    def test_the_deadline_of_a_call_is_configurable(self) -> None:
        flight = fly(AT_4, FaultRule(call="move_to", nth=1, effect="hang"), call_timeout=0.25)

        assert flight.result.cause == "MotionError: robot.move_to() did not answer within 0.25 s"
        assert tail(flight.events) == [("stop", 1.25, "fault"), ("end", 1.25, "fault")]

    def test_arriving_late_gets_the_travel_time_on_top_of_the_deadline(self) -> None:
        flight = fly(AT_4, FaultRule(call="arrived", nth=1, effect="hang"), call_timeout=0.5)

        # Commit at 1 s, 8 s of travel to 4 m, then 0.5 s of deadline.
        assert flight.result.cause == "MotionError: robot.arrived() did not answer within 8.5 s"
        assert tail(flight.events) == [("stop", 9.5, "fault"), ("end", 9.5, "fault")]
        assert flight.robot.distance == 4.0

    def test_a_late_answer_within_the_deadline_is_no_fault(self) -> None:
        flight = fly(AT_X_STAR, FaultRule(call="move_to", nth=1, effect="delay", delay=2.0))

        assert (flight.result.outcome, flight.result.route) == ("normal", "gate")
        assert flight.result.mission_time == 36.0  # 34 s, and 2 s the command was late

    def test_the_robot_really_stands_after_a_fault_mid_move(self) -> None:
        sim = simulated()
        # The 5th position() is the one read at the second cycle (2 s), 0.5 m into the drive.
        faulty = FaultyRobot(sim, FaultPlan(rules=(FaultRule(call="position", nth=5),)))

        async def mission() -> tuple[MissionResult, float, float]:
            result = await Executive(WORLD, faulty, ScriptedPlanner(MOVING), "parallel").run()
            here = await sim.position()
            await asyncio.sleep(60.0)
            return result, here, await sim.position()

        result, at_the_end, a_minute_later = run(mission())

        assert result.outcome == "fault"
        assert at_the_end == a_minute_later == result.position == 0.5

    def test_a_stop_that_fails_on_the_way_out_is_traced(self) -> None:
        flight = fly(
            MOVING,
            FaultRule(call="move_to", nth=2),
            FaultRule(call="stop", nth=1, effect="hang"),
            call_timeout=1.0,
        )

        assert flight.result.outcome == "fault"
        assert flight.events[-2] == E(
            "stop-failed",
            t=3.0,
            reason="fault",
            error="robot.stop() did not answer within 1 s",
        )


class TestObservationFaults:
    """Observing again, then the feasible plan, then stopping: what each failure leads to."""

    def test_a_failed_observation_is_tried_again_where_the_robot_stands(self) -> None:
        flight = fly(AT_X_STAR, FaultRule(call="observe", nth=1))

        assert flight.result.outcome == "normal"
        failed, observed = [e for e in flight.events if e["event"].startswith("observation")]
        assert failed == E(
            "observation-failed",
            t=21.0,
            x=10.0,
            attempt=1,
            tries=3,
            error="robot.observe() raised InjectedFault: injected fault: observe() call 1",
        )
        assert (observed["event"], observed["t"], observed["x"]) == ("observation", 23.0, 10.0)

    def test_when_every_try_before_x_star_fails_the_robot_falls_back_to_the_feasible_plan(
        self,
    ) -> None:
        flight = fly(AT_4, FaultRule(call="observe", nth=1, times=3))
        error = "robot.observe() raised InjectedFault: injected fault: observe() call {}"

        assert kinds(flight.events[:6]) == [
            "mission",
            "episode",
            "cycle",
            "commit",
            "retarget",
            "arrival",
        ]
        assert flight.events[6:] == [
            E("observation-failed", t=9.0, x=4.0, attempt=1, tries=3, error=error.format(1)),
            E("observation-failed", t=9.0, x=4.0, attempt=2, tries=3, error=error.format(2)),
            E("observation-failed", t=9.0, x=4.0, attempt=3, tries=3, error=error.format(3)),
            E("fallback", t=9.0, x=4.0, plan="feasible", target=10.0,
              error=error.format(3) + " (3 tries at x=4)"),
            E("retarget", t=9.0, x=4.0, eta=21.0, reason="fallback", speed=0.5, target=10.0),
            E("arrival", t=21.0, x=10.0, target=10.0),
            E("observation", t=23.0, x=10.0, classification="passable", mu=0.8, s=0.0,
              sigma=0.0, z=0.8),
            E("route", t=23.0, reason="passable", route="gate"),
            E("retarget", t=23.0, x=10.0, eta=34.0, reason="gate", speed=0.5, target=15.5),
            E("arrival", t=34.0, x=15.5, target=15.5),
            E("end", consistency="strict",
              t=34.0, cause=None, clock="virtual", cycles=1, distance=15.5, episodes=1,
              idle_time=1.0, mission_time=34.0, motion_time=31.0, observation_time=2.0,
              outcome="normal", planning_time=1.0, position=15.5, route="gate",
              route_reason="passable",
              seed=None,
              strategy="parallel", true_width=None, waiting_time=0.0),
        ]  # fmt: skip

    def test_observe_fallback_stop_stops_instead(self) -> None:
        flight = fly(AT_4, FaultRule(call="observe", nth=1, times=3), observe_fallback="stop")

        assert flight.result.cause == (
            "ObservationError: robot.observe() raised InjectedFault: injected fault: observe() "
            "call 3 (3 tries at x=4)"
        )
        assert tail(flight.events) == [("stop", 9.0, "fault"), ("end", 9.0, "fault")]

    def test_when_every_try_at_x_star_fails_the_robot_stops(self) -> None:
        flight = fly(AT_X_STAR, FaultRule(call="observe", probability=1.0))

        assert flight.result.outcome == "fault"
        assert flight.result.cause is not None
        assert flight.result.cause.endswith("observe() call 3 (3 tries at x=10)")
        assert flight.result.route is None
        assert kinds(flight.events)[-6:] == [
            "arrival",
            *["observation-failed"] * 3,
            "stop",
            "end",
        ]

    def test_the_retry_count_is_configurable(self) -> None:
        flight = fly(AT_X_STAR, FaultRule(call="observe", nth=1, times=5), observe_retries=5)

        assert flight.result.outcome == "normal"
        assert kinds(flight.events).count("observation-failed") == 5

    def test_observations_that_time_out_count_their_time(self) -> None:
        rule = FaultRule(call="observe", nth=1, times=2, effect="hang")
        flight = fly(AT_X_STAR, rule, call_timeout=1.0, observe_retries=1)

        # Arrived at 21 s; two tries of t_obs + 1 s each.
        assert flight.result.cause == (
            "ObservationError: robot.observe() did not answer within 3 s (2 tries at x=10)"
        )
        assert flight.result.observation_time == 6.0
        assert tail(flight.events) == [("stop", 27.0, "fault"), ("end", 27.0, "fault")]


class TestPlannerFaults:
    """The planner raising: a fault, its task gone, the robot stopped."""

    def test_a_planner_that_raises_mid_episode_ends_the_mission_with_the_robot_stopped(
        self,
    ) -> None:
        planner = ScriptedPlanner([MOVING[0][:2]], fail=ZeroDivisionError("float division by zero"))
        flight = fly([], planner=planner)

        assert flight.result.cause == (
            "PlannerError: the planner raised ZeroDivisionError: float division by zero"
        )
        assert tail(flight.events) == [("stop", 2.0, "fault"), ("end", 2.0, "fault")]
        assert flight.events[-2]["x"] == flight.result.position == 0.5
        assert planner.episodes[0].closed

    def test_a_planner_that_cannot_start_an_episode_is_a_planner_fault(self) -> None:
        flight = fly([])  # no script for episode 1

        assert flight.result.cause == (
            "PlannerError: the planner raised IndexError starting episode 1: episode 1 was "
            "started, but the planner has scripts for episodes 1 to 0"
        )

    def test_no_task_of_the_mission_outlives_a_planner_fault(self) -> None:
        planner = ScriptedPlanner([MOVING[0][:1]], fail=RuntimeError("boom"))

        async def mission() -> set[asyncio.Task[Any]]:
            await Executive(WORLD, simulated(), planner, "parallel").run()
            return asyncio.all_tasks() - {asyncio.current_task()}

        assert run(mission()) == set()


class TestConnectionDrop:
    """The link to the robot going down: a fault; the robot's side stops the robot."""

    def test_a_dropped_link_is_a_fault_and_the_stop_cannot_reach_the_robot(self) -> None:
        flight = fly(MOVING, FaultRule(call="move_to", nth=2, effect="drop"))

        cause = (
            "MotionError: robot.move_to() raised ConnectionResetError: connection dropped "
            "(injected) at move_to() call 2"
        )
        assert flight.events[-2:] == [
            E("stop-failed", t=2.0, reason="fault",
              error="robot.stop() raised ConnectionResetError: connection dropped: stop() after "
              "the link went down"),
            E("end", consistency="strict",
              t=2.0, cause=cause, clock="virtual", cycles=2, distance=0.5, episodes=1,
              idle_time=1.0, mission_time=2.0, motion_time=1.0, observation_time=0.0,
              outcome="fault", planning_time=2.0, position=0.5, route=None, route_reason=None,
              seed=None,
              strategy="parallel", true_width=None, waiting_time=0.0),
        ]  # fmt: skip
        assert flight.robot.distance == 0.5  # stopped by its own side of the link


class SlowStopRobot(SimulatedRobot):
    """A robot whose stop takes ``stop_time`` to be acknowledged (or never, for None)."""

    def __init__(self, stop_time: float | None) -> None:
        super().__init__(WORLD, true_width=0.8, rng=np.random.default_rng(0))
        self.stop_time = stop_time
        self.stops = 0

    async def stop(self) -> float:
        self.stops += 1
        if self.stop_time is None:
            await asyncio.Event().wait()
        else:
            await asyncio.sleep(self.stop_time)
        return await super().stop()


def cancel_after(
    seconds: float, robot: SimulatedRobot, *, message: str | None = None, **settings: Any
) -> tuple[Executive, list[dict[str, Any]], set[asyncio.Task[Any]]]:
    """Start a mission, cancel its task after ``seconds``; what is left afterwards."""
    trace = Trace.in_memory()
    executive = Executive(
        WORLD, robot, ScriptedPlanner(MOVING), "parallel", trace=trace, **settings
    )

    async def application() -> set[asyncio.Task[Any]]:
        task = asyncio.create_task(executive.run())
        await asyncio.sleep(seconds)
        task.cancel(message)
        with pytest.raises(asyncio.CancelledError):
            await task
        return asyncio.all_tasks() - {asyncio.current_task()}

    left = run(application())
    assert isinstance(trace.sink, MemorySink)
    return executive, trace.sink.events, left


class TestCancellation:
    """Cancelling the mission's task: a stop sent and awaited, no task left, the end traced."""

    def test_the_stop_is_awaited_and_the_trace_ends_saying_why(self) -> None:
        robot = SlowStopRobot(0.25)
        executive, events, left = cancel_after(2.5, robot)

        assert left == set()
        assert robot.stops == 1
        assert events[-2:] == [
            # Driving since 1 s at 0.5 m/s, until the stop was acknowledged at 2.75 s.
            E("stop", t=2.75, x=0.875, reason="cancelled"),
            E("end", consistency="strict",
              t=2.75, cause="the mission was cancelled", clock="virtual", cycles=2,
              distance=0.875, episodes=1, idle_time=1.0, mission_time=2.75, motion_time=1.75,
              observation_time=0.0, outcome="cancelled", planning_time=2.5, position=0.875,
              route=None, route_reason=None,
              seed=None, strategy="parallel", true_width=None, waiting_time=0.0),
        ]  # fmt: skip
        assert executive.partial().outcome == "cancelled"

    def test_the_cancel_message_is_the_cause(self) -> None:
        executive, events, _ = cancel_after(1.5, simulated(), message="watchdog: too slow")

        assert executive.partial().cause == "watchdog: too slow"
        assert events[-1]["cause"] == "watchdog: too slow"

    def test_a_stop_that_never_answers_still_lets_the_cancellation_finish(self) -> None:
        _, events, left = cancel_after(1.5, SlowStopRobot(None), call_timeout=0.5)

        assert left == set()
        assert events[-2:][0] == E(
            "stop-failed",
            t=2.0,
            reason="cancelled",
            error="robot.stop() did not answer within 0.5 s",
        )
        assert (events[-1]["event"], events[-1]["outcome"]) == ("end", "cancelled")

    def test_a_robot_cancelled_mid_move_stands_where_it_stopped(self) -> None:
        robot = simulated()
        executive, _, _ = cancel_after(1.5, robot)

        assert robot.distance == executive.partial().position == 0.25

    def test_cancelling_during_an_observation_stops_the_robot_too(self) -> None:
        robot = SlowStopRobot(0.0)
        trace = Trace.in_memory()
        executive = Executive(WORLD, robot, ScriptedPlanner(AT_X_STAR), "parallel", trace=trace)

        async def application() -> None:
            task = asyncio.create_task(executive.run())
            await asyncio.sleep(22.0)  # arrived at 21 s, observing until 23 s
            task.cancel()
            await asyncio.gather(task, return_exceptions=True)

        run(application())

        assert isinstance(trace.sink, MemorySink)
        assert kinds(trace.sink.events)[-3:] == ["arrival", "stop", "end"]
        assert (robot.stops, executive.partial().observation_time) == (1, 1.0)

    def test_a_failing_sibling_in_a_task_group_stops_the_mission(self) -> None:
        robot = simulated()
        trace = Trace.in_memory()
        executive = Executive(WORLD, robot, ScriptedPlanner(MOVING), "parallel", trace=trace)

        async def watchdog() -> None:
            await asyncio.sleep(1.5)
            raise TimeoutError("the watchdog bit")

        async def application() -> None:
            async with asyncio.TaskGroup() as group:
                group.create_task(executive.run())
                group.create_task(watchdog())

        with pytest.raises(ExceptionGroup) as info:
            run(application())

        assert info.group_contains(TimeoutError)
        assert isinstance(trace.sink, MemorySink)
        assert tail(trace.sink.events) == [("stop", 1.5, "cancelled"), ("end", 1.5, "cancelled")]


class TestFaultyRobot:
    """The fault injector itself: which calls it picks, and how they fail."""

    def test_nth_and_times_pick_exactly_those_calls_of_that_kind(self) -> None:
        robot = FaultyRobot(
            simulated(), FaultPlan(rules=(FaultRule(call="position", nth=2, times=2),))
        )

        async def calls() -> list[str]:
            outcomes = []
            for _ in range(5):
                try:
                    outcomes.append(str(await robot.position()))
                except InjectedFault as exc:
                    outcomes.append(str(exc))
            await robot.stop()
            return outcomes

        assert run(calls()) == [
            "0.0",
            "injected fault: position() call 2",
            "injected fault: position() call 3",
            "0.0",
            "0.0",
        ]
        assert [(i.call, i.n, i.effect) for i in robot.injections] == [
            ("position", 2, "raise"),
            ("position", 3, "raise"),
        ]

    def test_any_counts_every_call(self) -> None:
        robot = FaultyRobot(simulated(), FaultPlan(rules=(FaultRule(call="any", nth=3),)))

        async def calls() -> None:
            await robot.position()
            await robot.stop()
            with pytest.raises(InjectedFault, match=r"position\(\) call 2"):
                await robot.position()

        run(calls())

    @staticmethod
    def picked(seed: int, plan_seed: int | None = None) -> list[int]:
        plan = FaultPlan(seed=plan_seed, rules=(FaultRule(call="position", probability=0.3),))
        robot = FaultyRobot(simulated(), plan, seed=seed)

        async def calls() -> None:
            for _ in range(40):
                with contextlib.suppress(InjectedFault):
                    await robot.position()

        run(calls())
        return [i.n for i in robot.injections]

    def test_random_faults_are_the_same_for_the_same_seed(self) -> None:
        assert self.picked(1) == self.picked(1) != self.picked(2)
        assert 4 <= len(self.picked(1)) <= 20

    def test_the_plans_own_seed_wins_over_the_missions(self) -> None:
        assert self.picked(1, plan_seed=9) == self.picked(2, plan_seed=9)

    def test_a_dropped_link_fails_every_later_call_and_stops_the_robot(self) -> None:
        sim = simulated()
        robot = FaultyRobot(
            sim, FaultPlan(rules=(FaultRule(call="arrived", nth=1, effect="drop"),))
        )

        async def calls() -> list[str]:
            await robot.move_to(4.0, 0.5)
            await asyncio.sleep(2.0)
            errors = []
            for call in (robot.arrived, robot.position, robot.stop):
                try:
                    await call()
                except ConnectionResetError as exc:
                    errors.append(str(exc))
            await asyncio.sleep(10.0)
            return errors

        assert run(calls()) == [
            "connection dropped (injected) at arrived() call 1",
            "connection dropped: position() after the link went down",
            "connection dropped: stop() after the link went down",
        ]
        assert robot.dropped
        assert sim.distance == 1.0

    @pytest.mark.parametrize(
        ("rule", "problem"),
        [
            ({"call": "observe"}, "give nth (pick the n-th call) or probability"),
            ({"call": "observe", "nth": 1, "probability": 0.5}, "exactly one of them"),
            (
                {"call": "observe", "probability": 0.5, "times": 2},
                "times applies to a rule with nth",
            ),
            ({"call": "observe", "nth": 1, "effect": "delay"}, "effect delay needs delay > 0"),
            ({"call": "observe", "nth": 1, "delay": 1.0}, "delay applies to effect delay only"),
            ({"call": "look", "nth": 1}, "Input should be 'position', 'move_to'"),
            ({"call": "observe", "nth": 0}, "greater than or equal to 1"),
            ({"call": "observe", "probability": 1.5}, "less than or equal to 1"),
        ],
    )
    def test_a_bad_rule_says_what_was_expected(self, rule: dict[str, Any], problem: str) -> None:
        with pytest.raises(ValueError, match="validation error") as info:
            FaultRule.model_validate(rule)

        assert problem in str(info.value)


def write(tmp_path: Path, text: str) -> str:
    path = tmp_path / "faulty.yaml"
    path.write_text(TINY.read_text() + text)
    return str(path)


class TestCommandLine:
    """A scenario's faults: section; the CLI's message and exit status for each outcome."""

    def cli(self, capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
        status = main(list(argv))
        captured = capsys.readouterr()
        return status, captured.out, captured.err

    @pytest.mark.parametrize(
        ("faults", "status", "message"),
        [
            (
                "  - {call: observe, probability: 1.0}\n",
                1,
                "pacexec: hiding mission: fault: ObservationError: robot.observe() raised "
                "InjectedFault: injected fault: observe() call 6 (3 tries at x=1)\n",
            ),
            (
                "  - {call: move_to, nth: 1, effect: drop}\n",
                1,
                "pacexec: hiding mission: fault: MotionError: robot.move_to() raised "
                "ConnectionResetError: connection dropped (injected) at move_to() call 1\n",
            ),
            (
                "  - {call: arrived, nth: 1, effect: hang}\nexecutive: {call_timeout: 0.5}\n",
                1,
                "pacexec: hiding mission: fault: MotionError: robot.arrived() did not answer "
                "within ",
            ),
            ("  - {call: observe, nth: 1, times: 2}\n", 0, ""),
        ],
    )
    def test_each_fault_exits_with_its_status_and_one_line_saying_why(
        self,
        capsys: pytest.CaptureFixture[str],
        tmp_path: Path,
        faults: str,
        status: int,
        message: str,
    ) -> None:
        path = write(tmp_path, f"faults:\n  rules:\n{faults}")
        code, out, err = self.cli(capsys, path)

        assert (code, err[: len(message)]) == (status, message)
        assert err.count("\n") == (1 if message else 0)
        assert "Traceback" not in err
        outcome = [line for line in out.splitlines() if line.startswith("  outcome")]
        assert len(outcome) == (1 if status else 0)

    def test_faults_make_the_same_trace_every_run(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        path = write(tmp_path, "faults:\n  rules:\n  - {call: any, probability: 0.2}\n")
        a, b = tmp_path / "a.jsonl", tmp_path / "b.jsonl"
        self.cli(capsys, path, "--trace", str(a), "--strategy", "all")
        self.cli(capsys, path, "--trace", str(b), "--strategy", "all")

        assert a.read_bytes() == b.read_bytes()
        assert b"observation-failed" in a.read_bytes() or b"fault" in a.read_bytes()

    def test_a_bad_faults_section_is_a_mistake_of_the_user(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        path = write(tmp_path, "faults:\n  rules:\n  - {call: observe, nth: 1, effect: melt}\n")
        code, out, err = self.cli(capsys, path)

        assert (code, out) == (2, "")
        assert err == (
            f"pacexec: error: {path}: faults.rules.0.effect: Input should be 'raise', 'hang', "
            "'delay' or 'drop', got 'melt'\n"
        )

    @pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
    def test_ctrl_c_on_the_virtual_clock_stops_the_robot_and_exits_130(
        self,
        capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch,
        tmp_path: Path,
    ) -> None:
        class InterruptedEpisode:
            """Presses Ctrl-C during its second cycle."""

            def __init__(self) -> None:
                self.reports = list(MOVING[0])

            def __aiter__(self) -> InterruptedEpisode:
                return self

            async def __anext__(self) -> CycleReport:
                report = self.reports.pop(0)
                if report.cycle == 1:
                    signal.raise_signal(signal.SIGINT)
                await asyncio.sleep(report.cycle_time)
                return report

            def robot_moved(self, position: float) -> None:
                pass

            async def aclose(self) -> None:
                pass

        class InterruptedPlanner:
            def episode(self, *args: Any, **kwargs: Any) -> InterruptedEpisode:
                return InterruptedEpisode()

        def factory(world: World, timing: str, scenario: Scenario) -> Planner:
            return InterruptedPlanner()

        monkeypatch.setattr(mission, "anytime_planner", factory)
        trace = tmp_path / "t.jsonl"
        code, out, err = self.cli(
            capsys, str(TINY), "--trace", str(trace), "--strategy", "parallel"
        )

        assert (code, err) == (
            130,
            f"pacexec: wrote the trace to {trace} (4 events)\npacexec: interrupted\n",
        )
        assert "  outcome    cancelled: the mission was cancelled" in out
        assert tail(read_trace(trace))[0][::2] == ("stop", "cancelled")
        assert tail(read_trace(trace))[1][::2] == ("end", "cancelled")
