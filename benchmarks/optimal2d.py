"""The 2-D optimal reference on the shipped one-gate maps: costs, first actions, time, checks.

Run it as ``python benchmarks/optimal2d.py`` (``--help`` for the options). For ``office`` and
``corner`` at p_passable 0.1 .. 0.9 it solves the one-gate programme
(:func:`pacexec.optimal_plan2d`) at the lattice spacing ``--spacing`` (default 0.5 m) and prints
the optimum with the hallway-now action (section 9) and without it (the forced look), the
hallway at once, the first action (the point looked from, or "hallway"), and the real time of
each of the two solves. ``--mc N`` adds a seeded Monte Carlo run of N missions of each policy
(95 % CI, control variates); ``--corridor`` compares ``corridor2d.yaml`` with the 1-D
:func:`pacexec.optimal_plan` at p 0.1, 0.25, 0.4, 0.8 with and without the hallway now.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _common import machine

from pacexec import World, optimal_plan, optimal_plan2d
from pacexec._model.map2d import Map2D, load_map2d
from pacexec._planning.optimal2d import (
    DEFAULT_RESOLUTION,
    HALLWAY,
    OptimalPolicy2D,
    estimate_cost,
    root_belief,
    solve_work,
)
from pacexec._planning.optimal2d.problem import GateProblem

MAPS = Path(__file__).resolve().parents[1] / "scenarios" / "maps"
P_VALUES = tuple(round(0.1 * i, 1) for i in range(1, 10))
CORRIDOR_P = (0.1, 0.25, 0.4, 0.8)


def read_map(name: str, spacing: float) -> Map2D:
    """The built map ``scenarios/maps/<name>.yaml`` at the lattice ``spacing``."""
    document: dict[str, Any] = yaml.safe_load((MAPS / f"{name}.yaml").read_text("utf-8"))
    return load_map2d(document["world2d"], spacing=spacing)


def solve(problem: GateProblem, world: Map2D, p: float, detour_now: bool) -> tuple[Any, float]:
    """(policy, seconds) of one solve at p."""
    belief = root_belief(world, p_passable=p)
    start = time.perf_counter()
    policy = OptimalPolicy2D(problem, belief, DEFAULT_RESOLUTION, detour_now=detour_now)
    return policy, time.perf_counter() - start


def first_action(policy: OptimalPolicy2D) -> str:
    """The policy's first action as text: the look point, or the hallway."""
    first = policy.first_action()
    if first == HALLWAY:
        return "hallway"
    x, y = policy.problem.points[first]
    return f"look ({x:g}, {y:g})"


def sweep(name: str, spacing: float, n_mc: int, seed: int) -> None:
    """The table of one map over P_VALUES."""
    world = read_map(name, spacing)
    problem = GateProblem.from_map(world)
    work = solve_work(problem.n_looks, DEFAULT_RESOLUTION)
    print(
        f"\n## {name}: spacing {spacing:g} m, {problem.n_looks} looks, resolution "
        f"{DEFAULT_RESOLUTION.to_dict()}, work {work:.3g}"
    )
    hallway = problem.hallway_from(world.start)
    header = (
        f"{'p':>4} {'optimum':>9} {'forced':>9} {'hallway':>9} {'saves':>7}  "
        f"{'first (hallway now)':<22} {'first (forced)':<18} {'t now':>6} {'t forced':>8}"
    )
    if n_mc:
        header += (
            f"  {'MC now':>9} {'+-95%':>7} {'rel':>9}  {'MC forced':>9} {'+-95%':>7} {'rel':>9}"
        )
    print(header)
    for p in P_VALUES:
        now, t_now = solve(problem, world, p, True)
        forced, t_forced = solve(problem, world, p, False)
        v_now, v_forced = now.root_value(), forced.root_value()
        line = (
            f"{p:4.1f} {v_now:9.4f} {v_forced:9.4f} {hallway:9.4f} "
            f"{100 * (v_forced - v_now) / v_forced:6.2f}%  {first_action(now):<22} "
            f"{first_action(forced):<18} {t_now:5.2f}s {t_forced:7.2f}s"
        )
        if n_mc:
            for policy in (now, forced):
                mc = estimate_cost(policy, np.random.default_rng(seed), n_mc)
                line += f"  {mc.mean:9.4f} {mc.half_width:7.4f} {100 * mc.relative_error:+8.3f}%"
        print(line, flush=True)


def corridor() -> None:
    """corridor2d.yaml against the 1-D reference of the matching World."""
    world = read_map("corridor2d", 0.5)
    print("\n## corridor2d against the 1-D optimum (same detour_now on both sides)")
    print(
        f"{'p':>5} {'now':>5} {'2-D':>12} {'1-D':>12} {'rel diff':>10} {'first 2-D':>10} {'1-D':>6}"
    )
    for p in CORRIDOR_P:
        for now in (True, False):
            one = optimal_plan(
                World(p_passable=p, detour_now=now), estimate_error=False, forced_look=False
            )
            two = optimal_plan2d(world, p_passable=p, detour_now=now, forced_look=False)
            first2 = "hallway" if two.hallway_first else f"{two.first_point[0]:g}"
            first1 = "hallway" if one.hallway_first else f"{one.first_observation:g}"
            rel = (two.optimal_cost - one.optimal_cost) / one.optimal_cost
            print(
                f"{p:5.2f} {now!s:>5} {two.optimal_cost:12.6f} {one.optimal_cost:12.6f} "
                f"{rel:+10.2e} {first2:>10} {first1:>6}",
                flush=True,
            )


def main(argv: list[str] | None = None) -> None:
    """Parse the options and print the tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--maps", nargs="+", default=["office", "corner"])
    parser.add_argument("--spacing", type=float, default=0.5, help="lattice spacing [m]")
    parser.add_argument("--mc", type=int, default=0, help="Monte Carlo missions per policy")
    parser.add_argument("--seed", type=int, default=0, help="seed of the Monte Carlo runs")
    parser.add_argument("--corridor", action="store_true", help="corridor2d against 1-D")
    args = parser.parse_args(argv)
    print(f"# benchmarks/optimal2d.py: {machine()}")
    for name in args.maps:
        sweep(name, args.spacing, args.mc, args.seed)
    if args.corridor:
        corridor()


if __name__ == "__main__":
    main()
