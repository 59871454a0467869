"""The corridor's planner run to exhaustion on a 2-D map, against the 2-D optimal reference.

Run it as ``python benchmarks/exhaustion2d.py`` (``--help`` for the options). For each shipped
one-gate map (``office``, ``corner``), each p_passable and both settings of ``detour_now`` it
runs one :class:`pacexec.AnytimePlanner` episode from the map's start with planning free
(``timing="none"``, the shipped predictor) until no candidate is left to refine, and solves
:func:`pacexec.optimal_plan2d` (one gate, exactly). It prints the exhausted plan's cost C_FP*,
the optimum, their ratio, both first actions (the point looked from, or "hallway") and the
distance between the two first points, the cycles, and the wall time of each. Both count from
the start, with the same prior, lattice and model; the planner's plans must look at the
points of its lattice (the optimum too), so a ratio below 1 would be a bug.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import yaml
from _common import machine

from pacexec import AnytimePlanner, MapWorld, PlannerSettings, optimal_plan2d
from pacexec._model.map2d import Map2D, load_map2d
from pacexec._planning.optimal2d import root_belief
from pacexec._planning.planner import run_to_exhaustion

MAPS = Path(__file__).resolve().parents[1] / "scenarios" / "maps"


def built(name: str, spacing: float) -> Map2D:
    document = yaml.safe_load((MAPS / f"{name}.yaml").read_text(encoding="utf-8"))
    return load_map2d(document["world2d"], spacing=spacing)


def first(point: tuple[float, float], hallway: bool) -> str:
    return "hallway" if hallway else f"({point[0]:.1f}, {point[1]:.1f})"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--maps", nargs="+", default=["office", "corner"])
    parser.add_argument("--p", type=float, nargs="+", default=[0.1, 0.4, 0.7, 0.9])
    parser.add_argument("--spacing", type=float, default=0.5)
    args = parser.parse_args()
    print(f"machine: {machine()}")
    print(
        "  map     p  detour_now   exhausted     optimum   ratio  planner's first   "
        "optimum's first  apart [m]  cycles  plan [s]  optimum [s]"
    )
    worst = 0.0
    for name in args.maps:
        map2d = built(name, args.spacing)
        for p in args.p:
            for detour_now in (False, True):
                world = MapWorld(map2d, detour_now=detour_now)
                belief = root_belief(map2d, 0, p_passable=p)
                began = time.perf_counter()
                planner = AnytimePlanner(world, settings=PlannerSettings(timing="none"))
                reports, _ = run_to_exhaustion(planner, world.start_point(), belief)
                plan_time = time.perf_counter() - began
                last = reports[-1]
                began = time.perf_counter()
                optimum = optimal_plan2d(
                    map2d, belief=belief, detour_now=detour_now, forced_look=False
                )
                optimum_time = time.perf_counter() - began
                ratio = last.c_fp_star / optimum.optimal_cost
                worst = max(worst, ratio)
                mine = last.fp_star_first
                theirs = optimum.first_point
                apart = (
                    math.dist(mine, theirs)
                    if not (last.fp_star_hallway or optimum.hallway_first)
                    else float("nan")
                )
                print(
                    f"{name:>6} {p:4.1f}  {detour_now!s:>10} {last.c_fp_star:11.4f} "
                    f"{optimum.optimal_cost:11.4f} {ratio:7.4f}  "
                    f"{first(mine, last.fp_star_hallway):>15}  "
                    f"{first(theirs, optimum.hallway_first):>15}  {apart:9.2f}  "
                    f"{len(reports):6d}  {plan_time:8.2f}  {optimum_time:11.2f}"
                )
    print(f"worst ratio exhausted / optimum: {worst:.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
