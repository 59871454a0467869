"""Speed of the planner: (bin x action) evaluations per second and episode wall time.

Usage: ``.venv/bin/python benchmarks/bench_planner.py [--quick]``

What is measured, on one core (the process is pinned to one CPU where the OS allows it), with
:func:`time.perf_counter`:

- **kernel**: a :class:`~pacexec._planning.PlanForest` for the default scenario (p_passable 0.4)
  from x0, every candidate refined step by step until no open node is left (capped at 3 steps
  for grids of 101 points and more); evaluations / wall time of the expansions. Best of
  ``repeats`` runs.
- **episode**: one :class:`~pacexec.AnytimePlanner` episode from x0 run to exhaustion
  (no commitment, ``timing="none"``, shipped learned predictor, virtual clock): its wall time,
  including the predictor and the bookkeeping, and its evaluations / that time. Best of
  ``repeats`` runs.

for grids of 21, 51, 101, 201 points and K = 4, 8, 16, 32 bins. Targets, at the default world
(21 points, K = 8): kernel >= 1,000,000 evaluations/s and episode < 0.5 s. Exits 1 when a
target is missed.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

from pacexec._model import World
from pacexec._planning import (
    AnytimePlanner,
    PlanForest,
    PlannerSettings,
    default_predictor,
    run_to_exhaustion,
)

GRIDS = (21, 51, 101, 201)
KS = (4, 8, 16, 32)
TARGET_RATE = 1_000_000.0
TARGET_EPISODE = 0.5


def kernel(world: World, settings: PlannerSettings, max_steps: int) -> tuple[int, float]:
    forest = PlanForest(world, world.x0, world.prior, settings=settings, archive=False)
    evaluations, elapsed = 0, 0.0
    for _ in range(max_steps):
        if forest.open_counts().sum() == 0:
            break
        began = time.perf_counter()
        rec = forest.expand()
        elapsed += time.perf_counter() - began
        evaluations += rec.evaluations
    return evaluations, elapsed


def episode(world: World, settings: PlannerSettings) -> tuple[int, int, float]:
    settings = settings.model_copy(update={"timing": "none"})
    planner = AnytimePlanner(world, default_predictor(), settings=settings)
    began = time.perf_counter()
    reports, _ = run_to_exhaustion(planner, world.x0, world.prior)
    elapsed = time.perf_counter() - began
    evaluations = round(sum(r.c_exp_next for r in reports[:-1]) / settings.tau)
    evaluations += settings.n_bins * settings.n_grid  # cycle 0
    return len(reports), evaluations, elapsed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="grids 21 and 51 only")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    default_predictor()  # load once, outside the timings
    grids = GRIDS[:2] if args.quick else GRIDS
    print(
        "| grid | K | kernel evaluations | kernel evaluations/s | episode cycles | "
        "episode evaluations | episode wall [s] | episode evaluations/s |"
    )
    print("|---|---|---|---|---|---|---|---|")
    results: dict[tuple[int, int], tuple[float, float]] = {}
    for n in grids:
        for k in KS:
            world = World(p_passable=0.4)
            settings = PlannerSettings(n_grid=n, n_bins=k)
            repeats = args.repeats if n * k <= 51 * 16 else 1
            steps = 100 if n < 101 else 3
            best_rate, ev = 0.0, 0
            for _ in range(repeats):
                ev, dt = kernel(world, settings, steps)
                best_rate = max(best_rate, ev / dt if dt > 0 else float("inf"))
            best_ep, cycles, ep_ev = float("inf"), 0, 0
            for _ in range(repeats):
                cycles, ep_ev, dt = episode(world, settings)
                best_ep = min(best_ep, dt)
            results[(n, k)] = (best_rate, best_ep)
            print(
                f"| {n} | {k} | {ev:,} | {best_rate:,.0f} | {cycles} | {ep_ev:,} | "
                f"{best_ep:.4f} | {ep_ev / best_ep:,.0f} |",
                flush=True,
            )
    rate, wall = results[(21, 8)]
    ok_rate, ok_wall = rate >= TARGET_RATE, wall < TARGET_EPISODE
    print(
        f"\ntargets at the default world (21 points, K = 8): kernel {rate:,.0f} evaluations/s "
        f"(target >= {TARGET_RATE:,.0f}: {'met' if ok_rate else 'MISSED'}); episode to "
        f"exhaustion {wall:.4f} s (target < {TARGET_EPISODE} s: "
        f"{'met' if ok_wall else 'MISSED'})"
    )
    return 0 if ok_rate and ok_wall else 1


if __name__ == "__main__":
    sys.exit(main())
