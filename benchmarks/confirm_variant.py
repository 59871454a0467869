"""A variant of `hiding` measured, not shipped: commit mid-cycle on the coarse pass's word.

Usage: ``.venv/bin/python benchmarks/confirm_variant.py [--samples 500] [--p 0.1,0.15,0.2]``

`hiding` commits before the end of a sliced cycle 0 only when the robot is blocked and FP*
is *bracketed* (its grid neighbours evaluated). With ``SlicedPlanner(confirm="likely")`` FP*
also counts as bracketed once it is the episode's likely incumbent (the coarse pass's, or
the prepared hint after an "unknown") and evaluated, which
saves the two bracketing slices (0.8 s at tau 0.05) where the robot is blocked; the price is
that a mid-cycle commitment is not the finished cycle's FP* in the worlds where the coarse
argmin is one grid point off. Same worlds as the sweep (``task_world``, seed 0), paired.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from _common import machine

from pacexec import load_scenario, run_mission_sync
from pacexec._edges.mission import sliced_planner_factory
from pacexec._edges.sweep import MeanCI, SweepSpec, SweepTask, parse_p_range, task_world

ROOT = Path(__file__).resolve().parent.parent


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=500)
    parser.add_argument("--p", default="0.1,0.15,0.2,0.25,0.3,0.4")
    parser.add_argument(
        "--scenario",
        type=Path,
        default=ROOT / "scenarios" / "p040.yaml",
        help="the world (default: the paper's, forced to look; a sweep sets p)",
    )
    args = parser.parse_args(argv)
    scenario = load_scenario(args.scenario)
    variant = sliced_planner_factory(confirm="likely")
    print(
        f"confirm variant on {args.scenario.name}: N = {args.samples} worlds per p, seed 0; "
        f"{machine()}\n"
    )
    print("| p | hiding idle [s] | variant idle [s] | hiding mission [s] | variant mission [s] "
          "| saved by the variant [s] | missions looking elsewhere |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    for p in parse_p_range(args.p):
        spec = SweepSpec(scenario, (p,), args.samples, strategies=("hiding",))
        rows = []
        for sample in range(args.samples):
            world, _, _ = task_world(spec, SweepTask(p, sample))
            a = run_mission_sync(world, strategy="hiding", clock="virtual")
            b = run_mission_sync(world, strategy="hiding", clock="virtual", planner=variant)
            looks_a = [o.position for o in a.observations]
            looks_b = [o.position for o in b.observations]
            rows.append((a.idle_time, b.idle_time, a.mission_time, b.mission_time,
                         looks_a != looks_b))  # fmt: skip
        data = np.array(rows, dtype=np.float64)
        saved = MeanCI.of(data[:, 2] - data[:, 3])
        differ = int(data[:, 4].sum())
        print(f"| {p:g} | {data[:, 0].mean():.2f} | {data[:, 1].mean():.2f} | "
              f"{data[:, 2].mean():.2f} | {data[:, 3].mean():.2f} | "
              f"{saved.mean:+.3f} ± {saved.half_width:.3f} | {differ} |")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
