"""Accuracy of the optimal reference (:mod:`pacexec._planning.optimal`): convergence, Monte Carlo.

Usage: ``.venv/bin/python benchmarks/optimal_convergence.py [--quick]``

For the default world with p_passable in {0.1, 0.25, 0.4, 0.8}:

0. **Looking again in place**: the optimal cost when a look after an "unknown" outcome may be
   at the same grid point (the default, what a mission's new planning episode may do) and when
   it must be strictly ahead (``reobserve=False``, the reference before that fix).
1. **Joint refinement**: the optimal cost at the default
   :class:`~pacexec._planning.optimal.Resolution` scaled by 1/4, 1/2, 1, 2, 4 (every grid at
   once), with the relative change from the previous row and from the finest, the first
   observation point and the solve's wall time.
2. **One grid at a time** (p_passable 0.1, the slowest to converge): each of n_u, n_precision,
   n_quad and the precision reach max_looks at 1/4 .. 1 of the 2x resolution, the others held
   at 2x; relative to 4x.
3. **Monte Carlo**: seeded missions of the default-resolution policy
   (:func:`~pacexec._planning.optimal.simulation.simulate_missions`): the mean with its 99 %
   half-width, plain and with the true passability as a control variate, z = (MC - DP) /
   standard error, and how often the policy looks again in place.

Exits 1 when the default resolution is not within 0.1 % of the finest or a Monte Carlo mean
misses the DP value by more than its 99 % half-width (plain estimate).
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np

from pacexec._model.world import World
from pacexec._planning.optimal import HALLWAY, OptimalPolicy, Resolution, solve_optimal
from pacexec._planning.optimal.simulation import simulate_missions

PS = (0.1, 0.25, 0.4, 0.8)
FACTORS = (0.25, 0.5, 1.0, 2.0, 4.0)
Z99 = 2.576
TARGET = 1e-3


def world_at(p: float) -> World:
    """The default world at ``p`` with the paper's forced look (``detour_now=False``): the
    worlds whose accuracy RESULTS.md records (with the hallway action the optimum of p 0.1-0.4
    is the hallway at once, 60 s exactly; ``benchmarks/where_looking_pays.py`` compares both)."""
    return World.model_validate({"p_passable": p, "detour_now": False})


def root_cost(policy: OptimalPolicy) -> tuple[float, float]:
    """(cost, first observation) from x0; the first observation is NaN for the hallway."""
    first = policy.first_index()
    where = math.nan if first == HALLWAY else float(policy.grid[first])
    return policy.root_value(), where


def in_place() -> None:
    print("## Looking again in place (default resolution)\n")
    print("| p | optimal [s] | first | strictly ahead [s] | first | saved by looking in place |")
    print("|---|---|---|---|---|---|")
    for p in PS:
        world = world_at(p)
        cost, first = root_cost(solve_optimal(world))
        ahead, ahead_first = root_cost(solve_optimal(world, reobserve=False))
        print(
            f"| {p} | {cost:.4f} | {first:g} | {ahead:.4f} | {ahead_first:g} "
            f"| {ahead - cost:.4f} s ({(ahead - cost) / ahead:.2%}) |"
        )
    print()


def joint(factors: tuple[float, ...]) -> bool:
    print("## Joint refinement (default resolution scaled by f)\n")
    print(
        "| p | f | n_u | n_precision | n_quad | max_looks | cost [s] | rel. change | vs finest "
        "| first | time |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    ok = True
    for p in PS:
        world = world_at(p)
        rows: list[tuple[float, Resolution, float, float, float]] = []
        for f in factors:
            res = Resolution().scaled(f)
            start = time.perf_counter()
            cost, first = root_cost(solve_optimal(world, resolution=res, max_work=math.inf))
            rows.append((f, res, cost, first, time.perf_counter() - start))
        finest = rows[-1][2]
        previous: float | None = None
        for f, res, cost, first, seconds in rows:
            change = "" if previous is None else f"{(cost - previous) / previous:+.1e}"
            versus = (cost - finest) / finest
            if f == 1.0 and abs(versus) > TARGET:
                ok = False
            print(
                f"| {p} | {f:g} | {res.n_u} | {res.n_precision} | {res.n_quad} | {res.max_looks} "
                f"| {cost:.6f} "
                f"| {change} | {versus:+.1e} | {first:g} | {seconds:.2f} s |"
            )
            previous = cost
    print()
    return ok


def one_at_a_time(reference_factor: float) -> None:
    p = 0.1
    world = world_at(p)
    base = Resolution().scaled(reference_factor)
    finest = Resolution().scaled(2 * reference_factor)
    reference, _ = root_cost(solve_optimal(world, resolution=finest, max_work=math.inf))
    print(
        f"## One grid at a time (p = {p}; others at {base}; "
        f"reference {reference:.6f} at {finest})\n"
    )
    print("| grid | size | cost [s] | vs reference |")
    print("|---|---|---|---|")
    for name in ("n_u", "n_precision", "n_quad", "max_looks"):
        for f in (0.25, 0.5, 1.0):
            sizes = base.to_dict()
            sizes[name] = getattr(base.scaled(f), name)
            cost, _ = root_cost(
                solve_optimal(world, resolution=Resolution(**sizes), max_work=math.inf)
            )
            print(
                f"| {name} | {sizes[name]} | {cost:.6f} | {(cost - reference) / reference:+.1e} |"
            )
    print()


def monte_carlo(missions: int, chunk: int, seed: int) -> bool:
    print(f"## Monte Carlo ({missions:,} missions per world, seed {seed}, default resolution)\n")
    print(
        "| p | DP cost [s] | MC mean ± 99 % | z | with control variate ± 99 % | z "
        "| looks in place / mission | missions looking in place | time |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    ok = True
    for p in PS:
        world = world_at(p)
        policy = solve_optimal(world)
        expected, _ = root_cost(policy)
        rng = np.random.default_rng([seed, round(1000 * p)])
        start = time.perf_counter()
        costs_parts, widths_parts, in_place_parts = [], [], []
        for done in range(0, missions, chunk):
            n = min(chunk, missions - done)
            widths = rng.normal(world.prior.mu, world.sigma0, n)
            flown = simulate_missions(policy, rng, n, widths=widths)
            costs_parts.append(flown.costs)
            in_place_parts.append(flown.in_place)
            widths_parts.append(widths)
        seconds = time.perf_counter() - start
        costs = np.concatenate(costs_parts)
        looked_again = np.concatenate(in_place_parts)
        passable = (np.concatenate(widths_parts) > world.robot_width).astype(np.float64)
        se = costs.std(ddof=1) / math.sqrt(costs.size)
        beta = np.cov(costs, passable)[0, 1] / passable.var(ddof=1)
        adjusted = costs - beta * (passable - p)
        se_cv = adjusted.std(ddof=1) / math.sqrt(costs.size)
        z = (costs.mean() - expected) / se
        z_cv = (adjusted.mean() - expected) / se_cv
        if abs(z) > Z99:
            ok = False
        print(
            f"| {p} | {expected:.4f} | {costs.mean():.4f} ± {Z99 * se:.4f} "
            f"({Z99 * se / expected:.2%}) | {z:+.2f} | {adjusted.mean():.4f} ± {Z99 * se_cv:.4f} "
            f"({Z99 * se_cv / expected:.3%}) | {z_cv:+.2f} | {looked_again.mean():.3f} "
            f"| {np.mean(looked_again > 0):.1%} | {seconds:.1f} s |"
        )
    print()
    return ok


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="up to 2x, 100k missions")
    parser.add_argument("--seed", type=int, default=1998)
    args = parser.parse_args()
    factors = FACTORS[:-1] if args.quick else FACTORS
    in_place()
    ok = joint(factors)
    one_at_a_time(1.0 if args.quick else 2.0)
    ok = monte_carlo(100_000 if args.quick else 1_000_000, 100_000, args.seed) and ok
    print("all targets met" if ok else "TARGET MISSED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
