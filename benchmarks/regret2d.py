"""The bounded-regret consistency criterion against the strict one, on a 2-D map, paired.

Run it as ``python benchmarks/regret2d.py`` (``--help`` for the options). For each p it samples
N worlds of the scenario (seeds 0..N-1: the same true widths and measurement noise for every
strategy, as a sweep does) and runs ``hiding`` (the strict criterion, docs/model.md section 11)
and ``hiding`` with ``Strategy.regret`` = each bound given: the robot may head for points that
cost a remaining candidate at most that much extra path. It prints, per p and strategy, the
mean mission time with its 95 % half-width (t), its ratio to the 2-D optimum
(:func:`pacexec.optimal_plan2d`, the scenario's ``detour_now``), the mean idle time, and the
paired saving over strict ``hiding`` with its 95 % half-width. The bounds are chosen before the
run, not tuned: one lattice spacing (0.5 m) and four (2 m).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np
from _common import half_width, machine

from pacexec import run
from pacexec._edges.mission import Mission
from pacexec._edges.optimal_summary import scenario_optimal_cost
from pacexec._edges.scenario import Scenario, load_scenario
from pacexec._executive import STRATEGIES, Strategy, with_consistency

ROOT = Path(__file__).resolve().parents[1]


def strategies(bounds: list[float]) -> list[Strategy]:
    hiding = with_consistency(STRATEGIES["hiding"], "strict")  # regret relaxes the strict one
    return [hiding] + [
        dataclasses.replace(hiding, name=f"hiding-regret-{b:g}", regret=b) for b in bounds
    ]


def one_world(args: tuple[str, float, int, list[float]]) -> list[tuple[float, float]]:
    path, p, seed, bounds = args
    scenario = load_scenario(path).with_p_passable(p)
    out = []
    for strategy in strategies(bounds):
        result = run(Mission(scenario, strategy=strategy, seed=seed).run())
        out.append((result.mission_time, result.idle_time))
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default=str(ROOT / "benchmarks/scenarios/office_look.yaml"))
    parser.add_argument("--p", type=float, nargs="+", default=[0.2, 0.5, 0.8])
    parser.add_argument("--samples", type=int, default=100)
    parser.add_argument("--bounds", type=float, nargs="+", default=[0.5, 2.0])
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    print(f"machine: {machine()}")
    print(f"scenario {args.scenario}, N = {args.samples} worlds per p (seeds 0..N-1)")
    began = time.perf_counter()
    names = [s.name for s in strategies(args.bounds)]
    base: Scenario = load_scenario(args.scenario)
    with ProcessPoolExecutor(args.workers) as pool:
        for p in args.p:
            tasks = [(args.scenario, p, seed, args.bounds) for seed in range(args.samples)]
            rows = np.asarray(list(pool.map(one_world, tasks)))  # (N, strategies, 2)
            optimum = scenario_optimal_cost(base.with_p_passable(p))
            print(f"\np {p:g}: optimum {optimum:.2f} s")
            print(
                f"  {'strategy':22s} {'mission [s]':>16s} {'/ optimum':>10s} {'idle [s]':>9s}"
                f" {'saved vs strict hiding [s]':>27s}"
            )
            for k, name in enumerate(names):
                times, idle = rows[:, k, 0], rows[:, k, 1]
                saved = rows[:, 0, 0] - times
                saved_text = "" if k == 0 else f"{saved.mean():8.2f} +- {half_width(saved):5.2f}"
                print(
                    f"  {name:22s} {times.mean():8.2f} +- {half_width(times):5.2f} "
                    f"{times.mean() / optimum:10.4f} {idle.mean():9.2f} {saved_text:>27s}"
                )
    print(f"\n{time.perf_counter() - began:.0f} s wall")
    return 0


if __name__ == "__main__":
    sys.exit(main())
