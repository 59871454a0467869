"""Refinement run to exhaustion (no commitment) against the optimal reference.

Usage: ``.venv/bin/python benchmarks/exhaustion.py [--mc N] [--ks 4,8,16] [--quick] [--hallway]``

For the default world with p_passable 0.1, 0.25, 0.4, 0.8, and for further worlds that differ
in sigma0, the vision noise, t_obs, v_max and the detour length, one planning episode from x0
is refined until it is exhausted (shipped learned predictor, which also decides the
alternatives kept below the root). Printed: the exhausted C_FP*, its gap above the optimal
plan's expected cost (:func:`pacexec.optimal_plan`, continuous beliefs, zero planning
time, looks in place allowed) with the optimum's own error estimate, FP*'s first observation
point against the optimum's (and their distance in grid steps), the episode's evaluations and
wall time, and a seeded Monte Carlo estimate of what the exhausted plan really costs when
executed (:func:`pacexec._planning.plans.reference.simulate_plan`), as a Markdown table. Exits 1
when a gap exceeds 0.5 % or a first point lies more than one grid step from the optimum's.

Every world keeps the paper's forced look (``detour_now`` false), as the table in
benchmarks/RESULTS.md does; ``--hallway`` allows the hallway without looking in the planner
and in the optimum alike.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from pacexec._model import World
from pacexec._planning import (
    AnytimePlanner,
    PlannerSettings,
    default_predictor,
    run_to_exhaustion,
)
from pacexec._planning.optimal import optimal_plan
from pacexec._planning.plans.reference import simulate_plan

#: (label, world parameters) of every case; K is set per run.
CASES: list[tuple[str, dict[str, float]]] = [
    ("default p 0.1", {"p_passable": 0.1}),
    ("default p 0.25", {"p_passable": 0.25}),
    ("default p 0.4", {"p_passable": 0.4}),
    ("default p 0.8", {"p_passable": 0.8}),
    ("sigma0 0.1, p 0.25", {"p_passable": 0.25, "sigma0": 0.1}),
    ("sigma0 0.3, p 0.4", {"p_passable": 0.4, "sigma0": 0.3}),
    ("vision a 0.02, p 0.1", {"p_passable": 0.1, "vision_a": 0.02}),
    ("vision a 0.005, p 0.1", {"p_passable": 0.1, "vision_a": 0.005}),
    ("t_obs 1, p 0.25", {"p_passable": 0.25, "t_obs": 1.0}),
    ("t_obs 4, p 0.4", {"p_passable": 0.4, "t_obs": 4.0}),
    ("v_max 1, p 0.25", {"p_passable": 0.25, "v_max": 1.0}),
    ("l_detour 50, p 0.25", {"p_passable": 0.25, "l_detour": 50.0}),
    ("l_detour 20, p 0.6", {"p_passable": 0.6, "l_detour": 20.0}),
]
TARGET_GAP = 0.005


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mc", type=int, default=200_000, help="Monte Carlo missions per plan")
    parser.add_argument("--ks", default="8", help="comma-separated bin counts K (default 8)")
    parser.add_argument("--quick", action="store_true", help="the four default worlds only")
    parser.add_argument(
        "--hallway", action="store_true", help="allow the hallway without looking (detour_now)"
    )
    args = parser.parse_args(argv)
    ks = [int(k) for k in args.ks.split(",")]
    predictor = default_predictor()
    cases = CASES[:4] if args.quick else CASES
    print(
        "| world | K | optimal [s] (error est.) | cycles | evaluations | wall [s] | "
        "exhausted C_FP* [s] | gap | FP* first [m] | optimal first [m] | steps apart | "
        "MC of the plan [s] |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    ok = True
    for label, params in cases:
        world = World.model_validate({"detour_now": args.hallway, **params})
        opt = optimal_plan(world)
        err = abs(opt.error_estimate or 0.0)
        for k in ks:
            settings = PlannerSettings(n_bins=k, timing="none")
            planner = AnytimePlanner(world, predictor, settings=settings)
            began = time.perf_counter()
            reports, episode = run_to_exhaustion(planner, world.x0, world.prior)
            wall = time.perf_counter() - began
            evaluations = round(sum(r.c_exp_next for r in reports[:-1]) / settings.tau)
            evaluations += settings.n_bins * settings.n_grid  # cycle 0
            last = reports[-1]
            plan = episode.incumbent()
            mc = simulate_plan(world, plan, np.random.default_rng(11), args.mc)
            se = float(mc.std() / np.sqrt(mc.size))
            gap = (last.c_fp_star - opt.optimal_cost) / opt.optimal_cost
            step = (world.x_star - world.x0) / (settings.n_grid - 1)
            apart = abs(last.fp_star_first - opt.first_observation) / step
            if k == 8 and (gap > TARGET_GAP or apart > 1.0 + 1e-9):
                ok = False
            print(
                f"| {label} | {k} | {opt.optimal_cost:.3f} ({100 * err:.3f} %) | "
                f"{len(reports)} | {evaluations:,} | {wall:.3f} | {last.c_fp_star:.3f} | "
                f"{100 * gap:+.2f} % | {last.fp_star_first:.1f} | {opt.first_observation:.1f} | "
                f"{apart:.0f} | {float(mc.mean()):.3f} ± {se:.3f} |",
                flush=True,
            )
    print(
        f"\ntargets at K = 8 (gap <= {100 * TARGET_GAP:.1f} %, first point within one grid "
        f"step): {'met' if ok else 'MISSED'}"
    )
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
