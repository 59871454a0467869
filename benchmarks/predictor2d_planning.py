"""Does a predictor learned on maps plan better on a map? Episodes to exhaustion, both predictors.

Usage: ``.venv/bin/python benchmarks/predictor2d_planning.py --data FILE [--maps office corner]
[--p 0.1 0.4 0.7 0.9] [--detour-now]``

For each shipped one-gate map and p_passable, one :class:`pacexec.AnytimePlanner` episode from
the map's start is run until nothing is left to refine (virtual clock, the planner's modelled
compute time per cycle; forced to look unless ``--detour-now``), once with the shipped 1-D
predictor and once with the data set FILE (``pacexec learn SCENARIO ...``). Printed per
episode: the exhausted plan's cost C_FP*, the cycles, the evaluations' modelled compute time
(the sum of the cycles' charges), and the modelled compute time until C_FP* first came within
0.1 % of the exhausted cost (the anytime quality: the sooner, the better the predictor
steers the refinement).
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

from pacexec import AnytimePlanner, MapWorld, PlannerSettings
from pacexec._model.map2d import load_map2d
from pacexec._planning.learning.shipped import default_predictor
from pacexec._planning.optimal2d import root_belief
from pacexec._planning.planner import run_to_exhaustion
from pacexec._planning.predictor import DataSet, ImprovementPredictor, KnnPredictor

MAPS = Path(__file__).resolve().parents[1] / "scenarios" / "maps"


def episode(world: MapWorld, p: float, predictor: ImprovementPredictor) -> tuple[float, ...]:
    belief = root_belief(world.map2d, 0, p_passable=p)
    planner = AnytimePlanner(world, predictor, settings=PlannerSettings())
    began = time.process_time()
    reports, _ = run_to_exhaustion(planner, world.start_point(), belief)
    cpu = time.process_time() - began
    final = reports[-1].c_fp_star
    charged = 0.0
    within = float("nan")
    for r in reports:
        charged += r.cycle_time
        if math.isnan(within) and r.c_fp_star <= final * 1.001:
            within = charged
    return final, float(len(reports)), charged, within, cpu


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, required=True)
    parser.add_argument("--maps", nargs="+", default=["office", "corner"])
    parser.add_argument("--p", type=float, nargs="+", default=[0.1, 0.4, 0.7, 0.9])
    parser.add_argument("--detour-now", action="store_true")
    args = parser.parse_args()
    learned = KnnPredictor(DataSet.load(args.data))
    predictors: dict[str, ImprovementPredictor] = {
        "shipped 1-D": default_predictor(),
        "maps": learned,
    }
    print(f"machine: {machine()}; data {args.data} ({len(learned.data)} nodes)\n")
    print(
        "| map | p | predictor | exhausted C_FP* [s] | cycles | charged to exhaustion [s] "
        "| charged until within 0.1 % [s] | CPU [s] |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for name in args.maps:
        document = yaml.safe_load((MAPS / f"{name}.yaml").read_text(encoding="utf-8"))
        world = MapWorld(load_map2d(document["world2d"]), detour_now=args.detour_now)
        for p in args.p:
            for label, predictor in predictors.items():
                final, cycles, charged, within, cpu = episode(world, p, predictor)
                print(
                    f"| {name} | {p:.1f} | {label} | {final:.4f} | {cycles:.0f} | "
                    f"{charged:.1f} | {within:.1f} | {cpu:.2f} |"
                )
    return 0


if __name__ == "__main__":
    sys.exit(main())
