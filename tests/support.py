"""Helpers shared by the tests of several layers: scripted reports and expected trace events."""

from __future__ import annotations

import asyncio
from collections.abc import Awaitable, Callable, Sequence
from dataclasses import dataclass
from typing import Any, TypeVar

import pytest

from pacexec import CycleReport, MissionResult, SimulatedRobot, World, run
from pacexec.testing import ScriptedPlanner, cycle_report

T = TypeVar("T")

one_core_each = pytest.mark.xdist_group("one-core-each")
"""Run on one pytest-xdist worker, one after another: a test that times the wall clock, or one
that starts a pool of processes (its own cores' worth of work). So no timing shares the machine
with a pool started by the suite itself, and no two pools run at once; the other worker still
runs the rest (``--dist loadgroup``)."""

WORLD = World()
"""The default world (v_max 0.5 m/s, t_obs 2 s, x* 10, gate 10.5, l_after 5, l_detour 30)."""


def report(
    cycle: int,
    fss: Sequence[float],
    fp: float,
    *,
    c_exp: float = 0.0,
    cycle_time: float = 1.0,
    c_new: float = 50.0,
    c_fp: float = 60.0,
    p_star: float | None = None,
    exhausted: bool = False,
    episode: int = 1,
    origin: float = 0.0,
) -> CycleReport:
    """A report; p* defaults to the first FSS point, min C_new to inf for an empty FSS."""
    return cycle_report(
        cycle,
        fss,
        fp,
        c_exp_next=c_exp,
        cycle_time=cycle_time,
        min_c_new=c_new,
        c_fp_star=c_fp,
        p_star=p_star,
        exhausted=exhausted,
        episode=episode,
        origin=origin,
    )


def E(event: str, **fields: Any) -> dict[str, Any]:  # noqa: N802  (reads like a trace line)
    """One expected trace event."""
    return {"event": event, **fields}


@dataclass
class Flight:
    """What one scripted mission left behind."""

    result: MissionResult
    events: list[dict[str, Any]]
    planner: ScriptedPlanner
    robot: SimulatedRobot


def check_invariants(flight: Flight, world: World, strategy: str) -> None:
    """What must hold for every mission of a consistent strategy."""
    result, events, robot = flight.result, flight.events, flight.robot
    assert result.outcome == "normal"
    # The robot never passes target_min while planning goes on.
    previous: dict[str, Any] | None = None
    for event in events:
        if event["event"] == "episode":
            previous = None
        elif event["event"] in ("cycle", "commit") and previous is not None:
            assert event["x"] <= previous["target_min"] + 1e-9
        if event["event"] == "cycle":
            previous = event
    # Sequential does not move while it plans.
    if strategy == "sequential":
        assert result.idle_time == pytest.approx(result.planning_time, abs=1e-9)
    # The mission ends at the destination, by the route it took.
    expected = world.x_gate + world.l_after if result.route == "gate" else world.x0 - world.l_detour
    assert result.position == pytest.approx(expected, abs=1e-9)
    if result.route == "gate":
        assert robot._true_width > world.robot_width
    # The times add up, and the executive's books agree with the robot's own.
    total = result.motion_time + result.observation_time + result.idle_time
    assert result.mission_time == pytest.approx(total, abs=1e-9)
    assert result.motion_time == pytest.approx(robot.moving_time, abs=1e-9)
    assert result.distance == pytest.approx(robot.distance, abs=1e-9)
    assert result.observation_time == pytest.approx(world.t_obs * len(result.observations))
    assert events[-1]["event"] == "end"


DECISION_KEYS = ("event", "episode", "cycle", "case", "fss", "p_star", "fp_star_first")


def decisions(events: list[dict[str, Any]]) -> list[tuple[Any, ...]]:
    """What was decided, in order, without the instants and positions (which jitter on a wall)."""
    kinds = {"cycle", "commit", "observation", "route", "blocked"}
    return [
        (*(e.get(k) for k in DECISION_KEYS), e.get("classification"), e.get("route"))
        for e in events
        if e["event"] in kinds
    ]


def on_virtual_clock(body: Callable[[], Awaitable[T]]) -> T:
    """``body()`` run to its end on a virtual-time loop of its own."""

    async def main() -> T:
        return await body()

    return run(main())


async def at(t: float) -> None:
    """Sleep until loop time ``t`` (the virtual clock starts at 0)."""
    await asyncio.sleep(t - asyncio.get_running_loop().time())
