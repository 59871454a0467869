"""The smallest robot of your own that pacexec can drive: fill in the five coroutines.

Usage: ``python examples/skeleton_robot.py [--clock virtual|wall]``

``SkeletonRobot`` speaks the :class:`pacexec.Robot` protocol (``docs/robot.md`` says what
each coroutine must do). Where a real robot would talk to its drive and its camera, this one
keeps a straight-line motion model on the running loop's clock and "measures" the gate with
the noise model of the world (``vision_a``, ``vision_n``: see ``examples/fit_vision.py`` for
fitting them to a camera). Replace the bodies marked ``# your robot:`` with calls to your own
drivers; keep the contracts: positions in metres on the gate world's line, times on the
running loop's clock, ``move_to`` answering at once.

Prints the outcome, the route and the time accounts of one mission (on the virtual clock;
on the wall clock the same, give or take milliseconds, after about 9 s)::

    mission normal: route gate in 8.80 s (motion 4.70, observation 2.00, idle 2.10, \
    waiting 0.00) on the virtual clock
      looked from x=2.05 m: 0.904 m, passable
"""

from __future__ import annotations

import argparse
import asyncio
import math
import sys

import numpy as np

import pacexec


class SkeletonRobot:
    """A :class:`pacexec.Robot`: five coroutines, positions [m], times on the loop's clock."""

    def __init__(self, world: pacexec.World, *, true_width: float, seed: int = 0) -> None:
        self.world = world
        self.true_width = true_width  # your robot: the real gate decides, not a number
        self.rng = np.random.default_rng(seed)
        self.x_from, self.t_from = world.x0, 0.0  # the move in progress: from here, then
        self.x_to, self.t_to = world.x0, 0.0  # to there, arriving then (loop time)
        self.arrival: asyncio.Event = asyncio.Event()
        self.arrival.set()

    def _now(self) -> float:
        return asyncio.get_running_loop().time()

    def _where(self, now: float) -> float:
        if now >= self.t_to or self.t_to == self.t_from:
            return self.x_to
        share = (now - self.t_from) / (self.t_to - self.t_from)
        return self.x_from + share * (self.x_to - self.x_from)

    async def position(self) -> float:
        """Where the robot is now [m]."""
        return self._where(self._now())  # your robot: read odometry / localisation

    async def move_to(self, target: float, speed: float) -> float:
        """Start heading for ``target`` at ``speed`` [m/s]; return at once with the arrival time.

        The arrival time is on the running loop's clock (``loop.time()``), not the wall's.
        """
        now = self._now()
        x = self._where(now)
        self.x_from, self.t_from = x, now
        self.x_to, self.t_to = target, now + abs(target - x) / speed  # your robot: send goal
        self.arrival.clear()
        asyncio.get_running_loop().call_at(self.t_to, self._arrive, self.t_to)
        return self.t_to

    def _arrive(self, due: float) -> None:
        if due == self.t_to:  # not a move that was redirected since
            self.arrival.set()

    async def stop(self) -> float:
        """Stop where the robot is; return that position [m]."""
        x = self._where(self._now())
        self.x_from = self.x_to = x
        self.t_from = self.t_to = self._now()  # your robot: brake
        self.arrival.set()
        return x

    async def arrived(self) -> float:
        """Wait for the move to end; return where it ended (short of the target: blocked)."""
        await self.arrival.wait()  # your robot: wait for "goal reached" or "blocked"
        return self.x_to

    async def observe(self, duration: float) -> float:
        """Stand and look at the gate for ``duration`` [s]; return its measured width [m]."""
        x = self._where(self._now())
        await asyncio.sleep(duration)  # your robot: grab frames, measure the gap
        distance = max(self.world.x_star - x, 0.0)
        sigma = self.world.vision_a * math.pow(distance, self.world.vision_n)
        return self.true_width + sigma * float(self.rng.standard_normal())


async def main(clock: str) -> pacexec.MissionResult:
    # The default world, four times faster, so that a wall-clock run takes about 9 s. The robot
    # starts 1 m before x*: from further back (already from halfway, as observing still takes
    # 2 s) it would take the hallway at once, without looking (docs/model.md section 10).
    world = pacexec.World(x0=1.5, x_star=2.5, x_gate=2.6, l_after=1.25, l_detour=7.5, vision_a=0.16)
    robot = SkeletonRobot(world, true_width=0.9, seed=0)
    planner = pacexec.AnytimePlanner(world, settings=pacexec.PlannerSettings(tau=0.0125))
    executive = pacexec.Executive(world, robot, planner, "parallel", call_timeout=2.0)
    result = await executive.run()
    print(
        f"mission {result.outcome}: route {result.route} in {result.mission_time:.2f} s "
        f"(motion {result.motion_time:.2f}, observation {result.observation_time:.2f}, "
        f"idle {result.idle_time:.2f}, waiting {result.waiting_time:.2f}) on the {clock} clock"
    )
    for obs in result.observations:
        print(
            f"  looked from x={obs.position:.2f} m: {obs.measurement:.3f} m, " + obs.classification
        )
    return result


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clock", choices=["virtual", "wall"], default="virtual")
    args = parser.parse_args()
    done = pacexec.run(main(args.clock), clock=args.clock)
    sys.exit(0 if done.outcome == "normal" else 1)
