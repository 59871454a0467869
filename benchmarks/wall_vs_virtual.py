"""Wall clock versus virtual clock: the same missions, the same decisions, at the same instants.

Usage: ``.venv/bin/python benchmarks/wall_vs_virtual.py [--scenario FILE] [--seeds 0 1]
[--strategies parallel sequential hiding] [--concurrent 2] [--repeat 20]``

Each (strategy, seed) mission of the scenario (default ``scenarios/p040.yaml``: a mission
takes 40-120 s of robot time) runs once on asyncio's own loop (``clock="wall"``: real sleeps,
the planner's work in a worker thread) and on the virtual clock, both traced. Every wall
mission has its own loop in its own process; ``--concurrent`` of them run at once (they sleep
almost all the time, so they hardly compete for the cores).

Compared, event by event (the traces' JSON lines):

- **decisions**: the sequence of events and every field of each event except those that
  measure time or the robot's position at a read (``t``, ``x``, ``eta``, ``d_to_min``,
  ``penalty`` and the end's time and distance totals): which cycle, the FSS, p*, FP*, the case
  of the commitment criterion, observation points, measurements, classifications, routes.
  These must be identical. Motion targets too, but within the position tolerance: expected
  gain heads for points that move with the robot's position read (:data:`TARGETS`).
- **instants**: the largest |t_wall - t_virtual| over all events of a mission, and the largest
  difference in the position-like fields listed above.
- **speed-up** of the virtual run: robot-seconds (mission time) per wall-second of running the
  virtual mission (``time.perf_counter`` around ``run_mission_sync``, best of ``--repeat``).

Targets: identical decisions, instants within 20 ms (``--max-dt``), virtual runs at least
1000 times faster than real time (``--min-speedup``) for a planner charged the shipped 50 ms an
evaluation, scaled by the scenario's tau below that (:func:`speedup_target`). Exits 1 when one
is missed.

Why the speed-up target scales: the virtual clock skips every wait, but not the planner's
real computation, which is the same work on either clock. A mission's virtual run therefore
takes about (evaluations x real seconds an evaluation), and its speed-up is at most
tau / (real seconds an evaluation), whatever the loop does. ``scenarios/tiny.yaml`` models a
planner 170 times faster (tau = 0.3 ms) to make a 2 s mission with several cycles, so its
target is 1000 x 0.3 / 50 = 6x (measured: about 80x); with ``timing: measured`` the clock is
charged the real CPU time itself, and there is no speed-up target.
"""

from __future__ import annotations

import argparse
import asyncio
import concurrent.futures
import math
import multiprocessing
import sys
import time
from pathlib import Path
from typing import Any

from _common import machine

from pacexec import (
    MemorySink,
    Mission,
    MissionResult,
    Trace,
    load_scenario,
    run,
    run_mission_sync,
)

ROOT = Path(__file__).resolve().parent.parent
#: Fields that measure time or a position read at an instant: compared with a tolerance.
TIMED = frozenset(
    {
        "t", "x", "eta", "d_to_min", "penalty", "mission_time", "motion_time", "idle_time",
        "planning_time", "observation_time", "waiting_time", "distance", "position", "clock",
        "began", "ended",
    }
)  # fmt: skip
#: Motion targets: a criterion that chooses its own (expected gain) heads for a point that
#: depends continuously on where the robot was read, so on the wall clock it moves by what the
#: position did. Compared as positions (with the others in "max abs dx"); the FSS, p*, FP*,
#: cases, commits, observation points and routes must still be identical.
TARGETS = frozenset({"target", "target_min"})


def _coordinates(value: object) -> tuple[float, ...] | None:
    """A number or a point ([x, y]) as coordinates, else None."""
    if isinstance(value, bool):
        return None
    if isinstance(value, float | int):
        return (float(value),)
    if (
        isinstance(value, list)
        and value
        and all(isinstance(c, float | int) and not isinstance(c, bool) for c in value)
    ):
        return tuple(float(c) for c in value)
    return None


async def _ticking(mission: Mission, period: float) -> MissionResult:
    """Run ``mission`` while a task wakes the loop every ``period`` seconds.

    Linux lets a poll/epoll timeout end up to 0.1 % late (the kernel's timer slack for
    select-like waits, at most 100 ms), so asyncio's timers fire about 1 ms late per second
    waited and the lag of a mission adds up. With a wake-up every few milliseconds no single
    wait is long enough to accumulate it.
    """

    async def tick() -> None:
        while True:  # noqa: ASYNC110 - waking the loop is the point, there is nothing to wait for
            await asyncio.sleep(period)

    ticker = asyncio.create_task(tick())
    try:
        return await mission.run()
    finally:
        ticker.cancel()


def traced(
    scenario_path: str, strategy: str, seed: int, clock: str, tick: float | None = None
) -> dict[str, Any]:
    """One traced mission; its events, its mission time and the real seconds it took."""
    scenario = load_scenario(scenario_path)
    sink = MemorySink()
    began = time.perf_counter()
    if tick is None:
        result = run_mission_sync(
            scenario,
            strategy=strategy,
            seed=seed,
            clock="wall" if clock == "wall" else "virtual",
            trace=Trace(sink),
        )
    else:
        mission = Mission(scenario, strategy=strategy, seed=seed, trace=Trace(sink))
        result = run(_ticking(mission, tick), clock="wall")
    return {
        "events": sink.events,
        "mission_time": result.mission_time,
        "real": time.perf_counter() - began,
        "outcome": result.outcome,
    }


def speed(scenario_path: str, strategy: str, seed: int, repeat: int) -> tuple[float, float]:
    """(best wall seconds of one virtual run, its mission time); untraced."""
    scenario = load_scenario(scenario_path)
    best, mission = float("inf"), 0.0
    for _ in range(repeat):
        began = time.perf_counter()
        mission = run_mission_sync(scenario, strategy=strategy, seed=seed).mission_time
        best = min(best, time.perf_counter() - began)
    return best, mission


#: The tau [s] that ``--min-speedup`` is meant for (the shipped planner speed).
SHIPPED_TAU = 0.05


def speedup_target(scenario_path: str, min_speedup: float) -> float:
    """``min_speedup`` scaled by the scenario's tau below the shipped one; 0 for measured timing."""
    settings = load_scenario(scenario_path).planner
    if settings.timing != "modelled":
        return 0.0
    return min_speedup * min(1.0, settings.tau / SHIPPED_TAU)


def compare(
    wall: list[dict[str, Any]], virtual: list[dict[str, Any]]
) -> tuple[str | None, float, float]:
    """(first decision that differs or None, largest |dt|, largest |dx|-like difference)."""
    max_dt = max_dx = 0.0
    for i, (w, v) in enumerate(zip(wall, virtual, strict=False)):
        if w.keys() != v.keys():
            return f"event {i}: fields {sorted(w)} vs {sorted(v)}", max_dt, max_dx
        for key in w:
            a, b = w[key], v[key]
            ca, cb = _coordinates(a), _coordinates(b)
            if (key in TIMED or key in TARGETS) and ca and cb and len(ca) == len(cb):
                gap = math.dist(ca, cb)
                if key == "t":
                    max_dt = max(max_dt, gap)
                else:
                    max_dx = max(max_dx, gap)
            elif key in TIMED and key != "clock" and a is None and b is None:
                continue
            elif key != "clock" and a != b:
                return f"event {i} ({v['event']}): {key} = {a!r} (wall) vs {b!r}", max_dt, max_dx
    if len(wall) != len(virtual):
        return f"{len(wall)} events (wall) vs {len(virtual)} (virtual)", max_dt, max_dx
    return None, max_dt, max_dx


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default=str(ROOT / "scenarios" / "p040.yaml"))
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--strategies", nargs="+", default=["parallel", "sequential", "hiding"])
    parser.add_argument("--concurrent", type=int, default=2, help="wall missions at once")
    parser.add_argument("--repeat", type=int, default=20, help="virtual runs timed per mission")
    parser.add_argument(
        "--tick",
        type=float,
        default=0.005,
        help="also run every wall mission with a task waking the loop this often [s] (0: not)",
    )
    parser.add_argument("--max-dt", type=float, default=0.020, help="target: largest |dt| [s]")
    parser.add_argument(
        "--min-speedup",
        type=float,
        default=1000.0,
        help="target: virtual speed at tau 50 ms (scaled by the scenario's tau below that)",
    )
    args = parser.parse_args(argv)
    missions = [(s, seed) for seed in args.seeds for s in args.strategies]
    modes: list[float | None] = [None] if args.tick <= 0 else [None, args.tick]
    print(f"wall vs virtual: {args.scenario}, {len(missions)} missions; {machine()}")
    print(f"wall missions run {args.concurrent} at a time, each on its own loop and process\n")
    began = time.perf_counter()
    context = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(args.concurrent, mp_context=context) as pool:
        walls = {
            (m, tick): pool.submit(traced, args.scenario, m[0], m[1], "wall", tick)
            for tick in modes
            for m in missions
        }
        virtuals = {m: traced(args.scenario, m[0], m[1], "virtual") for m in missions}
        speeds = {m: speed(args.scenario, m[0], m[1], args.repeat) for m in missions}
        results = {key: f.result() for key, f in walls.items()}
    elapsed = time.perf_counter() - began
    print(
        "| wall loop | strategy | seed | events | mission [s] | wall run [s] | decisions "
        "| max abs dt [ms] | max abs dx [mm] | virtual run [ms] | speed-up |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    failures: list[str] = []
    worst_dt: dict[float | None, float] = dict.fromkeys(modes, 0.0)
    slowest = float("inf")
    for tick in modes:
        loop_name = 'run(clock="wall")' if tick is None else f"+ wake-up every {tick * 1e3:g} ms"
        for m in missions:
            wall, virtual = results[(m, tick)], virtuals[m]
            differs, dt, dx = compare(wall["events"], virtual["events"])
            seconds, mission = speeds[m]
            speedup = mission / seconds
            worst_dt[tick] = max(worst_dt[tick], dt)
            slowest = min(slowest, speedup)
            print(
                f"| {loop_name} | {m[0]} | {m[1]} | {len(virtual['events'])} | "
                f"{virtual['mission_time']:.2f} | {wall['real']:.2f} | "
                f"{'identical' if differs is None else 'DIFFER'} | {dt * 1e3:.2f} | "
                f"{dx * 1e3:.2f} | {seconds * 1e3:.2f} | {speedup:,.0f}x |"
            )
            if differs is not None:
                failures.append(f"{m} ({loop_name}): decisions differ at {differs}")
    shipped = worst_dt[None]
    target = speedup_target(args.scenario, args.min_speedup)
    scaled = (
        ""
        if target == args.min_speedup
        else (
            f": {args.min_speedup:g}x scaled by the scenario's tau"
            if target
            else ": measured timing"
        )
    )
    print(
        f"\nlargest |dt| {shipped * 1e3:.2f} ms as shipped (target <= {args.max_dt * 1e3:g} ms)"
        + (f", {worst_dt[args.tick] * 1e3:.2f} ms with the wake-up" if args.tick > 0 else "")
        + f"; slowest virtual speed-up {slowest:,.0f}x (target >= {target:g}x{scaled}); "
        f"{elapsed:.0f} s in all"
    )
    if shipped > args.max_dt:
        failures.append(f"largest |dt| {shipped * 1e3:.2f} ms > {args.max_dt * 1e3:g} ms")
    if slowest < target:
        failures.append(f"virtual speed-up {slowest:.0f}x < {target:g}x")
    for failure in failures:
        print(f"MISSED: {failure}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
