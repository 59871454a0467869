"""Refinement run to exhaustion (no commitment) against the optimal reference.

Usage: ``.venv/bin/python benchmarks/exhaustion.py [--mc N]``

For the default world with p_passable 0.1, 0.25, 0.4, 0.8 and K = 4, 8, 16, 32 bins, one
planning episode from x0 is refined until it is exhausted, with the shipped learned predictor
("learned") and with the admissible predictor dC = dC_ub ("bound": no candidate that could
still win is dropped). Printed: the exhausted C_FP*, its gap above the optimal plan's expected
cost (:func:`pacexec.optimal_plan`, continuous beliefs, zero planning time), and a seeded
Monte Carlo estimate of what the exhausted plan really costs when executed
(:func:`pacexec._planning.plan_reference.simulate_plan`), as a Markdown table.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from pacexec._model import World
from pacexec._planning import (
    AnytimePlanner,
    ImprovementPredictor,
    PlannerSettings,
    UpperBoundPredictor,
    default_predictor,
    run_to_exhaustion,
)
from pacexec._planning.optimal import optimal_plan
from pacexec._planning.plan_reference import simulate_plan

P_PASSABLE = (0.1, 0.25, 0.4, 0.8)
KS = (4, 8, 16, 32)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mc", type=int, default=200_000, help="Monte Carlo missions per plan")
    args = parser.parse_args(argv)
    predictors: dict[str, ImprovementPredictor] = {
        "learned": default_predictor(),
        "bound": UpperBoundPredictor(),
    }
    print(
        "| p_passable | optimal [s] | K | predictor | cycles | exhausted C_FP* [s] | gap | "
        "FP* first [m] | optimal first [m] | MC of the plan [s] |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for p in P_PASSABLE:
        opt = optimal_plan(World(p_passable=p), estimate_error=False)
        world = World(p_passable=p)
        for k in KS:
            settings = PlannerSettings(n_bins=k, timing="none")
            for name, predictor in predictors.items():
                planner = AnytimePlanner(world, predictor, settings=settings)
                reports, episode = run_to_exhaustion(planner, world.x0, world.prior)
                last = reports[-1]
                plan = episode.incumbent()
                mc = simulate_plan(world, plan, np.random.default_rng(11), args.mc)
                se = float(mc.std() / np.sqrt(mc.size))
                gap = (last.c_fp_star - opt.optimal_cost) / opt.optimal_cost
                print(
                    f"| {p} | {opt.optimal_cost:.3f} | {k} | {name} | {len(reports)} | "
                    f"{last.c_fp_star:.3f} | {100 * gap:+.2f} % | {last.fp_star_first:.1f} | "
                    f"{opt.first_observation:.1f} | {float(mc.mean()):.3f} ± {se:.3f} |",
                    flush=True,
                )
    return 0


if __name__ == "__main__":
    sys.exit(main())
