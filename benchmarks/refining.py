"""What a refinement lever buys: ``hiding`` with it against ``hiding`` without it, paired.

Usage: ``.venv/bin/python benchmarks/refining.py [--lever sliced|provisional]
[--samples 500] [--workers 2] [--p 0.05:0.95:0.05] [--strategy hiding]``

Levers (``Strategy`` fields):

- ``sliced`` (on in the built-in sliced strategies): refinement cycles one candidate a slice
  (:mod:`pacexec._planning.hiding.refining`), against ``refine="whole"``;
- ``provisional`` (off in the built-in strategies): after the commitment keep refining while
  the robot drives to the observation point and switch to the planner's FP* while it is
  still ahead (``provisional=True``), against the built-in strategy.

Both meet the sweep's worlds (``task_world``: the same seeds, widths and noise as ``python -m
pacexec sweep ... --seed 0``), on the virtual clock. Printed per p: the paired saving (without
- with) of mission time and of idle time (mean ± 95 % CI, ``*`` beyond it), the mean mission
time with the lever, the share of missions whose decisions differ (the observation points or
the route), and the mean number of refinement slices a mission ran with the lever.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import dataclasses
import multiprocessing
import time
from pathlib import Path

from _common import machine

from pacexec import load_scenario
from pacexec._edges.mission import run_mission_sync
from pacexec._edges.sweep import MeanCI, SweepSpec, SweepTask, parse_p_range
from pacexec._edges.sweep.tasks import task_world
from pacexec._executive import STRATEGIES, Strategy

ROOT = Path(__file__).resolve().parent.parent

Row = tuple[float, float, float, float, bool, int]
"""p, mission time saved, idle time saved, mission time with the lever, whether decisions
differ, refinement slices."""


def pair(name: str, lever: str) -> tuple[Strategy, Strategy]:
    """The strategy without the lever and with it."""
    built_in = STRATEGIES[name]
    if lever == "sliced":
        return dataclasses.replace(built_in, name=f"{name}-whole", refine="whole"), built_in
    return built_in, dataclasses.replace(built_in, name=f"{name}-provisional", provisional=True)


def one(spec: SweepSpec, task: SweepTask, name: str, lever: str) -> Row:
    scenario, _width, _seed = task_world(spec, task)
    without_strategy, with_strategy = pair(name, lever)
    with_ = run_mission_sync(scenario, strategy=with_strategy, clock="virtual")
    without = run_mission_sync(scenario, strategy=without_strategy, clock="virtual")
    differ = [o.position for o in with_.observations] != [
        o.position for o in without.observations
    ] or with_.route != without.route
    slices = sum(1 for c in with_.cycle_log if c.cycle > 0)
    return (
        task.p,
        without.mission_time - with_.mission_time,
        without.idle_time - with_.idle_time,
        with_.mission_time,
        differ,
        slices,
    )


def batch(spec: SweepSpec, tasks: list[SweepTask], name: str, lever: str) -> list[Row]:
    return [one(spec, t, name, lever) for t in tasks]


def fmt(v: MeanCI) -> str:
    mark = "*" if abs(v.mean) > v.half_width else ""
    return f"{v.mean:+.3f} ± {v.half_width:.3f}{mark}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=500)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--p", default="0.05:0.95:0.05")
    parser.add_argument("--strategy", default="hiding", choices=["hiding", "sliced"])
    parser.add_argument("--lever", default="sliced", choices=["sliced", "provisional"])
    args = parser.parse_args(argv)
    spec = SweepSpec(
        load_scenario(ROOT / "scenarios" / "p040.yaml"),
        parse_p_range(args.p),
        args.samples,
        seed=0,
        strategies=(args.strategy,),
    )
    tasks = [SweepTask(p, s) for p in spec.p_values for s in range(spec.samples)]
    began = time.perf_counter()
    rows: list[Row] = []
    size = 25
    with concurrent.futures.ProcessPoolExecutor(
        max_workers=args.workers, mp_context=multiprocessing.get_context("spawn")
    ) as pool:
        futures = [
            pool.submit(batch, spec, tasks[i : i + size], args.strategy, args.lever)
            for i in range(0, len(tasks), size)
        ]
        for future in futures:
            rows.extend(future.result())
    took = time.perf_counter() - began
    without_strategy, with_strategy = pair(args.strategy, args.lever)
    print(f"refining: {with_strategy.name} against {without_strategy.name}; N = "
          f"{args.samples} worlds per p, seed 0; {len(rows) * 2} missions in {took:.0f} s on "
          f"{args.workers} workers; {machine()}\n")  # fmt: skip
    print("| p | mission saved [s] | idle saved [s] | mission with [s] | decisions differ | "
          "refinement slices a mission |")  # fmt: skip
    print("|---|---|---|---|---|---|")
    for p in spec.p_values:
        at = [r for r in rows if r[0] == p]
        saved = MeanCI.of(r[1] for r in at)
        idle = MeanCI.of(r[2] for r in at)
        mean = sum(r[3] for r in at) / len(at)
        differ = sum(r[4] for r in at) / len(at)
        slices = sum(r[5] for r in at) / len(at)
        print(f"| {p:g} | {fmt(saved)} | {fmt(idle)} | {mean:.2f} | {100 * differ:.1f} % | "
              f"{slices:.2f} |")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
