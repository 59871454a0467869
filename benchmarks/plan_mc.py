"""Claimed cost of exhausted plans against seeded Monte Carlo missions that follow them.

Usage: ``.venv/bin/python benchmarks/plan_mc.py [--missions N]``

For the default world with p_passable 0.1, 0.25, 0.4, 0.8, one planning episode from x0 is
refined to exhaustion (shipped learned predictor); its incumbent plan is then simulated with
:func:`pacexec._planning.plans.reference.simulate_plan` twice, with the same seed: "acting" pays the
classification's outcome (the model page's costs, which the planner's claim uses) and "truth at
gate" lets the true width decide at the gate (a wrong "passable" detours from the gate).
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from pacexec._model import World
from pacexec._planning import AnytimePlanner, PlannerSettings, run_to_exhaustion
from pacexec._planning.plans.reference import simulate_plan


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--missions", type=int, default=400_000)
    args = parser.parse_args(argv)
    print("| p_passable | claimed C_FP* [s] | MC acting [s] | gap | MC truth at gate [s] | gap |")
    print("|---|---|---|---|---|---|")
    for p in (0.1, 0.25, 0.4, 0.8):
        world = World(p_passable=p, detour_now=False)  # the paper's forced look, as RESULTS.md
        planner = AnytimePlanner(world, settings=PlannerSettings(timing="none"))
        _, episode = run_to_exhaustion(planner, 0.0, world.prior)
        plan = episode.incumbent()
        cells = []
        for truth in (False, True):
            costs = simulate_plan(
                world, plan, np.random.default_rng(5), args.missions, truth_at_gate=truth
            )
            mean, se = float(costs.mean()), float(costs.std() / np.sqrt(costs.size))
            cells.append(f"{mean:.3f} ± {se:.3f} | {100 * (mean - plan.cost) / plan.cost:+.2f} %")
        print(f"| {p} | {plan.cost:.3f} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
