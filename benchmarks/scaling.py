"""Scaling: sweep throughput with 1 and 2 workers; one mission's wall time against grid and bins.

Usage: ``.venv/bin/python benchmarks/scaling.py [--samples 200] [--rounds 2] [--seeds 10]``

1. **Throughput.** The sweep ``scenarios/p040.yaml --p 0.1:0.9:0.1 --samples N --seed 0``
   (every strategy: 4 missions a task) runs with 1 worker (in this process, as ``--workers 1``
   does) and with a pool of 2 (``--workers 2``: spawned processes, their start-up included),
   taking turns ``--rounds`` times so that noise on the shared machine falls on both; missions
   per second are the missions over the wall time of :func:`pacexec._sweep.run_sweep` (the
   optimal reference, computed once per p, is left out), best round. Both must give the same
   results bit for bit.
2. **Grid and bins.** The default world (p_passable 0.4, tau 0.05) with n_grid 21, 51, 101 and
   n_bins 4, 8, 16: the wall time of one ``run_mission_sync`` on the virtual clock, averaged over
   ``--seeds`` seeds (best of 3 passes), for ``parallel`` (the paper's criterion: with tau
   fixed, a bigger grid makes each cycle cost more robot time, so it refines less) and
   ``oracle`` (planning time free: refines until the FSS settles, so this is the planner's own
   work), with the robot-time mission length and cycles of seed 0.

Target: 2 workers give at least 1.5 times the missions per second of 1 (``--min-speedup``; the
machine has 2 cores). Exits 1 when missed, or when the two runs disagree.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

from _common import machine

from pacexec import load_scenario, run_mission_sync
from pacexec._edges.sweep import (
    SweepSpec,
    optimal_costs,
    parse_p_range,
    process_pool_runner,
    run_sweep,
)

ROOT = Path(__file__).resolve().parent.parent
GRIDS = (21, 51, 101)
BINS = (4, 8, 16)


def throughput(samples: int, rounds: int) -> tuple[dict[int, list[float]], int, bool]:
    scenario = load_scenario(ROOT / "scenarios" / "p040.yaml")
    spec = SweepSpec(scenario, parse_p_range("0.1:0.9:0.1"), samples, seed=0)
    optimal = optimal_costs(scenario, spec.p_values)
    missions = len(spec.tasks()) * len(spec.strategies)
    rates: dict[int, list[float]] = {1: [], 2: []}
    outcomes = {}
    for _ in range(rounds):
        for workers in (1, 2):
            began = time.perf_counter()
            done = run_sweep(spec, runner=process_pool_runner(workers), optimal=optimal)
            rates[workers].append(missions / (time.perf_counter() - began))
            outcomes[workers] = done.results
    return rates, missions, outcomes[1] == outcomes[2]


def mission_wall(n_grid: int, n_bins: int, strategy: str, seeds: int) -> tuple[float, float, int]:
    """(mean wall seconds of one mission over the seeds, best of 3; mission time, cycles)."""
    base = load_scenario(ROOT / "scenarios" / "p040.yaml")
    scenario = base.with_overrides(
        planner={**base.planner.model_dump(), "n_grid": n_grid, "n_bins": n_bins}
    )
    passes = []
    for _ in range(3):
        began = time.perf_counter()
        for seed in range(seeds):
            run_mission_sync(scenario, strategy=strategy, seed=seed)
        passes.append((time.perf_counter() - began) / seeds)
    first = run_mission_sync(scenario, strategy=strategy, seed=0)
    return min(passes), first.mission_time, first.cycles


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=200, help="worlds per p of the sweep")
    parser.add_argument("--rounds", type=int, default=2, help="turns of 1 and 2 workers")
    parser.add_argument("--seeds", type=int, default=10, help="missions per grid/bins cell")
    parser.add_argument("--min-speedup", type=float, default=1.5)
    args = parser.parse_args(argv)
    print(f"scaling; {machine()}\n")
    rates, missions, same = throughput(args.samples, args.rounds)
    best = {w: max(r) for w, r in rates.items()}
    ratio = best[2] / best[1]
    print(
        f"Sweep throughput: p040.yaml, 9 p values x {args.samples} worlds x 4 strategies = "
        f"{missions} missions, best of {args.rounds} rounds taken in turns\n"
    )
    print("| workers | missions/s (best) | all rounds | speed-up |")
    print("|---|---|---|---|")
    for w in (1, 2):
        rounds = ", ".join(f"{r:.0f}" for r in rates[w])
        print(f"| {w} | {best[w]:.0f} | {rounds} | {best[w] / best[1]:.2f}x |")
    print(f"\nresults of 1 and 2 workers identical: {same}\n")
    print(
        f"One mission's wall time (virtual clock, mean over {args.seeds} seeds, best of 3 passes;"
        " mission and cycles of seed 0):\n"
    )
    print("| n_grid | n_bins | parallel [ms] | mission [s] | cycles | oracle [ms] | mission [s] "
          "| cycles |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|")
    cells: dict[tuple[int, int], float] = {}
    for n_grid in GRIDS:
        for n_bins in BINS:
            par = mission_wall(n_grid, n_bins, "parallel", args.seeds)
            ora = mission_wall(n_grid, n_bins, "oracle", args.seeds)
            cells[(n_grid, n_bins)] = ora[0]
            print(
                f"| {n_grid} | {n_bins} | {par[0] * 1e3:.2f} | {par[1]:.1f} | {par[2]} | "
                f"{ora[0] * 1e3:.2f} | {ora[1]:.1f} | {ora[2]} |"
            )
    grid_growth = statistics.geometric_mean([cells[(101, k)] / cells[(21, k)] for k in BINS])
    bin_growth = statistics.geometric_mean([cells[(g, 16)] / cells[(g, 4)] for g in GRIDS])
    print(
        f"\noracle: grid 21 -> 101 multiplies a mission's wall time by {grid_growth:.1f} "
        f"(geometric mean over bins); bins 4 -> 16 by {bin_growth:.1f} (over grids)"
    )
    failures = []
    if ratio < args.min_speedup:
        failures.append(f"2 workers give {ratio:.2f}x the throughput of 1 (< {args.min_speedup})")
    if not same:
        failures.append("1 and 2 workers gave different results")
    print(
        f"\n2 workers / 1 worker = {ratio:.2f}x (target >= {args.min_speedup}x): "
        f"{'ok' if not failures else 'MISSED'}"
    )
    for failure in failures:
        print(f"MISSED: {failure}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
