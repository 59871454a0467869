"""pacexec inside a larger application: a mission, telemetry and a watchdog in one TaskGroup.

Everything runs on one event loop, on either clock: ``--clock virtual`` runs the whole
application in milliseconds and the same way every time; ``--clock wall`` in real time (about
two thirds of a second of mission with this world).

- The mission: pacexec's :class:`~pacexec.Executive` with its anytime planner, a simulated robot
  and the application's own commitment criterion, :func:`patient` (the paper's, but at most
  :data:`MAX_CYCLES` cycles an episode): replacing a criterion needs no change to pacexec.
- Telemetry samples the robot's position every ``--period`` seconds.
- A watchdog cancels the mission if it overruns ``--budget`` seconds; the executive then stops
  the robot and the trace says why.

When the mission ends, telemetry and the watchdog end with it; if any task fails, the
TaskGroup cancels the others, and the executive stops the robot on its way out.

Run it::

    python examples/robot_app.py --clock virtual
    python examples/robot_app.py --clock wall
    python examples/robot_app.py --budget 0.5      # the watchdog cancels the mission (exit 2)
"""

from __future__ import annotations

import argparse
import asyncio
import sys
from dataclasses import dataclass
from typing import Literal

import numpy as np

import pacexec

#: A fast world (the default one, twenty times smaller and four times faster). Like
#: scenarios/default.yaml, the robot starts halfway to x*, where looking pays: from further back
#: it would take the hallway at once, without looking (docs/model.md section 10).
WORLD = pacexec.World(
    x0=0.5,
    x_star=1.0,
    x_gate=1.05,
    l_after=0.5,
    l_detour=3.0,
    v_max=2.0,
    t_obs=0.05,
    vision_a=1.0,
    p_passable=0.4,
)
#: Its planner: a small tau, so that planning stays a share of the mission in this fast world.
PLANNER = pacexec.PlannerSettings(tau=0.0003)

MAX_CYCLES = 3
"""The most planning cycles :func:`patient` lets an episode run."""


def patient(view: pacexec.CycleView) -> pacexec.Verdict:
    """The paper's commitment criterion, but commit after :data:`MAX_CYCLES` cycles at most."""
    verdict = pacexec.paper_commitment(view)
    if not verdict.commit and view.report.cycle + 1 >= MAX_CYCLES:
        return pacexec.Verdict(True, f"after {MAX_CYCLES} cycles")
    return verdict


STRATEGY = pacexec.Strategy("patient", pacexec.towards_target_min, patient)
"""The application's strategy: the paper's consistency criterion and :func:`patient`."""


@dataclass
class Report:
    """What the application did: the mission's result and trace, and the telemetry."""

    result: pacexec.MissionResult
    events: list[dict[str, object]]
    samples: list[tuple[float, float]]
    """(time [s], position [m]) of the robot, every period."""


async def telemetry(
    robot: pacexec.Robot,
    mission: asyncio.Task[pacexec.MissionResult],
    period: float,
    samples: list[tuple[float, float]],
) -> None:
    """Sample the robot's position every ``period`` seconds until the mission is over."""
    loop = asyncio.get_running_loop()
    start = loop.time()
    while not mission.done():
        samples.append((loop.time() - start, await robot.position()))
        await asyncio.wait([mission], timeout=period)


async def watchdog(mission: asyncio.Task[pacexec.MissionResult], budget: float) -> None:
    """Cancel the mission if it is not over within ``budget`` seconds."""
    done, _ = await asyncio.wait([mission], timeout=budget)
    if not done:
        mission.cancel(f"watchdog: the mission overran its budget of {budget:g} s")


async def application(budget: float, period: float, seed: int = 0) -> Report:
    """Run the mission next to telemetry and a watchdog; what happened."""
    rng = np.random.default_rng(seed)
    robot = pacexec.SimulatedRobot(WORLD, true_width=0.9, rng=rng)
    sink = pacexec.MemorySink()
    planner = pacexec.AnytimePlanner(WORLD, settings=PLANNER)
    executive = pacexec.Executive(WORLD, robot, planner, STRATEGY, trace=pacexec.Trace(sink))
    samples: list[tuple[float, float]] = []
    async with asyncio.TaskGroup() as group:
        mission = group.create_task(executive.run(), name="mission")
        group.create_task(telemetry(robot, mission, period, samples), name="telemetry")
        group.create_task(watchdog(mission, budget), name="watchdog")
    # A cancelled mission has no return value; its executive keeps the result so far.
    result = executive.partial() if mission.cancelled() else mission.result()
    return Report(result, sink.events, samples)


def main(argv: list[str] | None = None) -> int:
    """The command line of the example; exit 0 (done), 1 (fault) or 2 (cancelled)."""
    parser = argparse.ArgumentParser(description="pacexec inside a larger application")
    parser.add_argument("--clock", choices=["virtual", "wall"], default="virtual")
    parser.add_argument("--budget", type=float, default=10.0, help="watchdog limit [s]")
    parser.add_argument("--period", type=float, default=0.05, help="telemetry period [s]")
    args = parser.parse_args(argv)
    clock: Literal["virtual", "wall"] = args.clock
    report = pacexec.run(application(args.budget, args.period), clock=clock)
    result = report.result
    print(f"mission: {result.outcome}" + (f" ({result.cause})" if result.cause else ""))
    print(
        f"  {result.clock} clock, {result.mission_time:.2f} s, route {result.route}, "
        f"{result.cycles} cycle{'' if result.cycles == 1 else 's'} "
        f"({', '.join(c.case for c in result.cycle_log)})"
    )
    x = [position for _, position in report.samples]
    print(f"telemetry: {len(x)} samples, x from {min(x):.2f} to {max(x):.2f} m")
    before = report.events[-2]
    why = f" (reason {before['reason']})" if "reason" in before else ""
    print(f"trace: {len(report.events)} events, the last two: {before['event']}{why}, end")
    return {"normal": 0, "fault": 1, "cancelled": 2}[result.outcome]


if __name__ == "__main__":
    sys.exit(main())
