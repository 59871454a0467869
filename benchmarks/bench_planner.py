"""Speed of the planner: (bin x action) evaluations per second and episode wall time.

Usage: ``.venv/bin/python benchmarks/bench_planner.py [--quick] [--full] [--repeats N]``

What is measured, on one core (the process is pinned to one CPU where the OS allows it), with
:func:`time.perf_counter`:

- **greedy kernel**: a :class:`~pacexec._planning.PlanForest` with its default rule (no
  alternatives: each bin state's best next point, looks in place included) for the default
  scenario (p_passable 0.4) from x0, every candidate refined step by step until no open node
  is left (capped at 3 steps for grids of 101 points and more); evaluations / wall time of the
  expansions (bookkeeping included). Best of ``repeats`` runs.
- **revised kernel**: the same with the shipped learned predictor deciding the alternatives
  (revisable choices, the planner's rule), every candidate refined, capped at 3 steps (2 from
  51 points: refining every candidate's alternatives grows fast).
- **episode**: one :class:`~pacexec.AnytimePlanner` episode from x0 run to exhaustion
  (no commitment, ``timing="none"``, shipped learned predictor, virtual clock): its wall time,
  including the predictor and the bookkeeping, and its evaluations / that time. Best of
  ``repeats`` runs.

for grids of 21, 51, 101 points (``--full``: and 201) and K = 4, 8, 16 bins (``--full``: and
32). The script also runs against code whose trees keep no alternatives
(``PYTHONPATH=<old tree>``): the revised kernel is then skipped. Targets, at the default world
(21 points, K = 8): kernels >= 1,000,000 evaluations/s and episode < 0.5 s. Exits 1 when a
target is missed.

The shipped predictor is loaded once, outside the timings. It also tabulates a bound of its
predictions, with which a forest skips the predictions that the bound already decides; that
makes loading it about 0.17 s longer (once per process).
"""

from __future__ import annotations

import argparse
import inspect
import os
import sys
import time

from pacexec._model import World
from pacexec._planning import (
    AnytimePlanner,
    ImprovementPredictor,
    PlanForest,
    PlannerSettings,
    default_predictor,
    run_to_exhaustion,
)

GRIDS = (21, 51, 101, 201)
KS = (4, 8, 16, 32)
TARGET_RATE = 1_000_000.0
TARGET_EPISODE = 0.5
#: Whether this PlanForest keeps alternatives below the root and takes a predictor.
REVISED = "predictor" in inspect.signature(PlanForest).parameters


def kernel(
    world: World,
    settings: PlannerSettings,
    max_steps: int,
    predictor: ImprovementPredictor | None = None,
) -> tuple[int, float]:
    if predictor is None:
        forest = PlanForest(world, world.x0, world.prior, settings=settings, archive=False)
    else:
        forest = PlanForest(
            world, world.x0, world.prior, settings=settings, archive=False, predictor=predictor
        )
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


def best_rate(
    world: World,
    settings: PlannerSettings,
    steps: int,
    repeats: int,
    pred: ImprovementPredictor | None,
) -> tuple[int, float]:
    rate, ev = 0.0, 0
    for _ in range(repeats):
        ev, dt = kernel(world, settings, steps, pred)
        rate = max(rate, ev / dt if dt > 0 else float("inf"))
    return ev, rate


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="grids 21 and 51 only")
    parser.add_argument("--full", action="store_true", help="also 201 points and K = 32")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    default_predictor()  # load once (its prediction-bound tables too), outside the timings
    grids = GRIDS[:2] if args.quick else GRIDS if args.full else GRIDS[:3]
    ks = KS if args.full else KS[:3]
    print(
        "| grid | K | greedy kernel evaluations | greedy kernel evaluations/s | "
        "revised kernel evaluations (3 steps, 2 from 51 points) | revised kernel evaluations/s"
        " | episode cycles | "
        "episode evaluations | episode wall [s] | episode evaluations/s |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    results: dict[tuple[int, int], tuple[float, float, float]] = {}
    for n in grids:
        for k in ks:
            world = World(p_passable=0.4)
            settings = PlannerSettings(n_grid=n, n_bins=k)
            repeats = args.repeats if n * k <= 51 * 16 else 1
            steps = 100 if n < 101 else 3
            ev, rate = best_rate(world, settings, steps, repeats, None)
            if REVISED:
                rev_ev, rev_rate = best_rate(
                    world, settings, 3 if n < 51 else 2, repeats, default_predictor()
                )
                rev = f"{rev_ev:,} | {rev_rate:,.0f}"
            else:
                rev_rate, rev = float("nan"), "- | -"
            best_ep, cycles, ep_ev = float("inf"), 0, 0
            for _ in range(repeats):
                cycles, ep_ev, dt = episode(world, settings)
                best_ep = min(best_ep, dt)
            results[(n, k)] = (rate, rev_rate, best_ep)
            print(
                f"| {n} | {k} | {ev:,} | {rate:,.0f} | {rev} | {cycles} | {ep_ev:,} | "
                f"{best_ep:.4f} | {ep_ev / best_ep:,.0f} |",
                flush=True,
            )
    rate, rev_rate, wall = results[(21, 8)]
    ok_rate = rate >= TARGET_RATE and (not REVISED or rev_rate >= TARGET_RATE)
    ok_wall = wall < TARGET_EPISODE
    print(
        f"\ntargets at the default world (21 points, K = 8): greedy kernel {rate:,.0f} and "
        f"revised kernel {rev_rate:,.0f} evaluations/s (target >= {TARGET_RATE:,.0f}: "
        f"{'met' if ok_rate else 'MISSED'}); episode to exhaustion {wall:.4f} s (target < "
        f"{TARGET_EPISODE} s: {'met' if ok_wall else 'MISSED'})"
    )
    return 0 if ok_rate and ok_wall else 1


if __name__ == "__main__":
    sys.exit(main())
