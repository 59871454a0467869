"""The same missions on the ideal robot and on IR-SIM's differential drive (issue 18, item 5).

Run it as ``python benchmarks/irsim_vs_ideal.py`` (``--help`` for the options; needs
``pacexec[sim]``). For each map, strategy, p and seed it runs the mission twice on the virtual
clock, once on :class:`~pacexec.MapRobot` (the ideal robot: the polyline at exactly ``v_max``)
and once on :class:`~pacexec.IRSimRobot` (IR-SIM integrates a differential drive with
acceleration limits and checks collisions; the follower turns in place, speeds up, brakes and
steers by pure pursuit), and prints the mission times, their difference, and the IR-SIM robot's
own account of it: seconds turning in place, speeding up and braking, and the rest of the path
following (:attr:`~pacexec.IRSimRobot.breakdown`, beyond ``metres / v_max``). What the
breakdown does not explain (``other``) is the executive deciding differently because the robot
is elsewhere at a report. ``late`` is the worst move's arrival after the robot's own estimate
(negative: early), to set against the executive's call deadline (``call_timeout``, 5 s);
``off`` is the largest distance of the pose from its path (the body has 5 cm of clearance to
the map's robot width).
"""

from __future__ import annotations

import argparse
import asyncio
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np
from _common import machine

from pacexec import run
from pacexec._edges.mission import Mission, RobotKind
from pacexec._edges.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]


class Lateness:
    """The latest ``arrived()`` answer against the last ``move_to``'s estimate [s] (negative:
    every move ended before its estimate)."""

    def __init__(self, robot: Any) -> None:
        self.eta = 0.0
        self.worst = -float("inf")
        move_to, arrived = robot.move_to, robot.arrived

        async def timed_move_to(target: Any, speed: float) -> float:
            self.eta = float(await move_to(target, speed))
            return self.eta

        async def timed_arrived() -> Any:
            end = await arrived()
            self.worst = max(self.worst, asyncio.get_running_loop().time() - self.eta)
            return end

        robot.move_to, robot.arrived = timed_move_to, timed_arrived


def one(path: Path, strategy: str, p: float, seed: int, robot: RobotKind) -> dict[str, Any]:
    scenario = load_scenario(path).with_p_passable(p)
    mission = Mission(scenario, strategy=strategy, seed=seed, robot=robot)
    late = Lateness(mission.robot)
    result = run(mission.run())
    out: dict[str, Any] = {
        "time": result.mission_time,
        "outcome": result.outcome,
        "route": result.route,
        "looks": [o.position for o in result.observations],
        "late": late.worst,
    }
    if robot == "irsim":
        out.update(mission.robot.breakdown)  # type: ignore[union-attr]
        out["off"] = mission.robot.max_cross_track  # type: ignore[union-attr]
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--maps", nargs="+", default=["office", "corner"])
    parser.add_argument("--strategies", nargs="+", default=["hiding", "sequential"])
    parser.add_argument("--p", nargs="+", type=float, default=[0.4, 0.8])
    parser.add_argument("--seeds", type=int, default=5, help="seeds 0..N-1 (default 5)")
    args = parser.parse_args()
    print(f"# {machine()}")
    head = (
        f"{'map':<7}{'strategy':<11}{'p':>4}{'seed':>5}{'ideal':>8}{'irsim':>8}{'diff':>7}"
        f"{'turn':>7}{'accel':>7}{'follow':>7}{'other':>7}{'late':>7}{'off':>6}  same"
    )
    started = time.perf_counter()
    for name in args.maps:
        path = ROOT / "scenarios" / "maps" / f"{name}.yaml"
        for strategy in args.strategies:
            print(head)
            rows = []
            for p in args.p:
                for seed in range(args.seeds):
                    ideal = one(path, strategy, p, seed, "ideal")
                    real = one(path, strategy, p, seed, "irsim")
                    diff = real["time"] - ideal["time"]
                    explained = real["turning"] + real["acceleration"] + real["following"]
                    same = real["route"] == ideal["route"] and real["looks"] == ideal["looks"]
                    ok = real["outcome"] == ideal["outcome"] == "normal"
                    rows.append((diff, real["turning"], real["acceleration"], real["following"]))
                    print(
                        f"{name:<7}{strategy:<11}{p:>4.1f}{seed:>5}{ideal['time']:>8.2f}"
                        f"{real['time']:>8.2f}{diff:>7.2f}{real['turning']:>7.2f}"
                        f"{real['acceleration']:>7.2f}{real['following']:>7.2f}"
                        f"{diff - explained:>7.2f}{real['late']:>7.2f}{real['off']:>6.3f}  "
                        f"{'yes' if same else 'no'}{'' if ok else ' [' + real['outcome'] + ']'}"
                    )
            mean = np.mean(np.asarray(rows), axis=0)
            print(
                f"{name} {strategy}: mean diff {mean[0]:.2f} s = turning {mean[1]:.2f} + "
                f"acceleration {mean[2]:.2f} + following {mean[3]:.2f} + other "
                f"{mean[0] - mean[1:].sum():.2f}\n"
            )
    print(f"# {time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
