"""The kill rule of alternatives below the root: predicted (shipped) against safe, exhausted.

Usage: ``.venv/bin/python benchmarks/safe_kill.py [--max-nodes N] [--quick]``

For every world of ``benchmarks/exhaustion.py`` (the paper's forced look), one bare
:class:`~pacexec._planning.PlanForest` from x0 (every candidate refined, no root FSS, shipped
learned predictor, K = 8) is expanded until no open node is left or the node guard stops it,
once with the shipped rule (an alternative dies once its *predicted* one-step improvement
cannot beat its state's best) and once with ``safe_kill=True`` (it dies only when a lower
bound of its cost, the gate's truth known at its point, cannot). Printed per world and rule:
the best C_temp and its gap above :func:`pacexec.optimal_plan`, its first point against the
optimum's, expansion steps, nodes, whether the guard stopped it, and wall time.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np
from _common import machine
from exhaustion import CASES

from pacexec._model import World
from pacexec._planning import PlanForest, PlannerSettings, default_predictor
from pacexec._planning.optimal import optimal_plan
from pacexec._planning.plans.forest import DEFAULT_MAX_NODES


def exhaust(forest: PlanForest[float]) -> int:
    """Expand every candidate until nothing is open (the guard closes what is left)."""
    steps = 0
    while forest.open_counts().sum():
        forest.expand()
        steps += 1
    return steps


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-nodes", type=int, default=DEFAULT_MAX_NODES)
    parser.add_argument("--quick", action="store_true", help="the four default worlds only")
    args = parser.parse_args(argv)
    predictor = default_predictor()
    settings = PlannerSettings(timing="none")
    print(f"machine: {machine()}; node guard {args.max_nodes:,}, K = {settings.n_bins}")
    print(
        "| world | rule | optimal [s] | best C_temp [s] | gap | first [m] | optimal first [m] |"
        " steps | nodes | guard | wall [s] |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for label, params in CASES[:4] if args.quick else CASES:
        world = World.model_validate({"detour_now": False, **params})
        opt = optimal_plan(world, settings=settings)
        for rule, safe in (("predicted", False), ("safe", True)):
            began = time.perf_counter()
            forest = PlanForest(
                world,
                world.x0,
                world.prior,
                settings=settings,
                predictor=predictor,
                max_nodes=args.max_nodes,
                safe_kill=safe,
            )
            steps = exhaust(forest)
            wall = time.perf_counter() - began
            best = int(np.argmin(forest.c_temp))
            cost = float(forest.c_temp[best])
            nodes = forest.node_count
            print(
                f"| {label} | {rule} | {opt.optimal_cost:.3f} | {cost:.3f} | "
                f"{100 * (cost - opt.optimal_cost) / opt.optimal_cost:+.2f} % | "
                f"{float(forest.cand_x[best]):.2f} | {opt.first_observation:.2f} | {steps} | "
                f"{nodes:,} | {'yes' if nodes >= args.max_nodes else 'no'} | {wall:.2f} |",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
