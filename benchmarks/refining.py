"""What slicing the refinement cycles buys: ``hiding`` against ``hiding`` with whole cycles.

Usage: ``.venv/bin/python benchmarks/refining.py [--samples 500] [--workers 2]
[--p 0.05:0.95:0.05] [--strategy hiding]``

The built-in sliced strategies run every cycle one candidate a slice
(:mod:`pacexec._planning.refining`); the same strategy with ``refine="whole"`` runs cycles
1, 2, ... whole, as before. Both meet the sweep's worlds (``task_world``: the same seeds,
widths and noise as ``python -m pacexec sweep ... --seed 0``), on the virtual clock. Printed
per p: the paired saving (whole - sliced) of mission time and of idle time (mean ± 95 % CI,
``*`` beyond it), the share of missions whose decisions differ (the observation points or the
route), and the mean number of refinement slices a mission ran.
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
from pacexec._executive import STRATEGIES

ROOT = Path(__file__).resolve().parent.parent

Row = tuple[float, float, float, bool, int]
"""p, mission time saved, idle time saved, whether decisions differ, refinement slices."""


def one(spec: SweepSpec, task: SweepTask, name: str) -> Row:
    scenario, _width, _seed = task_world(spec, task)
    sliced_strategy = STRATEGIES[name]
    whole_strategy = dataclasses.replace(sliced_strategy, name=f"{name}-whole", refine="whole")
    sliced = run_mission_sync(scenario, strategy=sliced_strategy, clock="virtual")
    whole = run_mission_sync(scenario, strategy=whole_strategy, clock="virtual")
    differ = [o.position for o in sliced.observations] != [
        o.position for o in whole.observations
    ] or sliced.route != whole.route
    slices = sum(1 for c in sliced.cycle_log if c.cycle > 0)
    return (
        task.p,
        whole.mission_time - sliced.mission_time,
        whole.idle_time - sliced.idle_time,
        differ,
        slices,
    )


def batch(spec: SweepSpec, tasks: list[SweepTask], name: str) -> list[Row]:
    return [one(spec, t, name) for t in tasks]


def fmt(v: MeanCI) -> str:
    mark = "*" if abs(v.mean) > v.half_width else ""
    return f"{v.mean:+.3f} ± {v.half_width:.3f}{mark}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=500)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--p", default="0.05:0.95:0.05")
    parser.add_argument("--strategy", default="hiding", choices=["hiding", "sliced"])
    args = parser.parse_args(argv)
    spec = SweepSpec(
        load_scenario(ROOT / "scenarios" / "default.yaml"),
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
            pool.submit(batch, spec, tasks[i : i + size], args.strategy)
            for i in range(0, len(tasks), size)
        ]
        for future in futures:
            rows.extend(future.result())
    took = time.perf_counter() - began
    print(f"refining: {args.strategy} (sliced refinement) against {args.strategy} with "
          f"refine='whole'; N = {args.samples} worlds per p, seed 0; {len(rows) * 2} missions "
          f"in {took:.0f} s on {args.workers} workers; {machine()}\n")  # fmt: skip
    print("| p | mission saved [s] | idle saved [s] | decisions differ | refinement slices a "
          "mission |")  # fmt: skip
    print("|---|---|---|---|---|")
    for p in spec.p_values:
        at = [r for r in rows if r[0] == p]
        saved = MeanCI.of(r[1] for r in at)
        idle = MeanCI.of(r[2] for r in at)
        differ = sum(r[3] for r in at) / len(at)
        slices = sum(r[4] for r in at) / len(at)
        print(f"| {p:g} | {fmt(saved)} | {fmt(idle)} | {100 * differ:.1f} % | {slices:.2f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
