"""Planner throughput of this tree against another commit's, in one run (ratios, not seconds).

Usage: ``.venv/bin/python benchmarks/planner_before_after.py OTHER_TREE [--rounds N]``

``OTHER_TREE`` is a checkout of another commit (``git worktree add /tmp/base <commit>``). Each
round runs, in a fresh process for each tree, alternately (so that a busy machine slows both
alike): the greedy kernel of ``bench_planner.py`` (a bare ``PlanForest`` of the default world,
21 points, K = 8, every candidate refined to exhaustion: evaluations / wall time of
``expand()``) and one ``AnytimePlanner`` episode run to exhaustion (``timing="none"``, the
shipped predictor, virtual clock: its wall time). It prints each round and the ratio of the
best figures (this tree / other). Both trees import their own ``pacexec`` (``PYTHONPATH``).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]

#: Runs in each tree's own interpreter process; written for the API both layouts share.
PROBE = r"""
import json, time
from pacexec import AnytimePlanner, World, run
from pacexec._planning import PlanForest, PlannerSettings, default_predictor

world, settings = World(), PlannerSettings()
best = 0.0
for _ in range(5):
    forest = PlanForest(world, world.x0, world.prior, settings=settings, archive=False)
    evaluations, elapsed = 0, 0.0
    while forest.open_counts().sum() > 0:
        began = time.perf_counter()
        evaluations += forest.expand().evaluations
        elapsed += time.perf_counter() - began
    best = max(best, evaluations / elapsed)
predictor = default_predictor()
quiet = settings.model_copy(update={"timing": "none"})
fastest = float("inf")
for _ in range(5):
    planner = AnytimePlanner(world, predictor, settings=quiet)

    async def exhaust():
        async for _report in planner.episode(world.x0, world.prior):
            pass

    began = time.perf_counter()
    run(exhaust())
    fastest = min(fastest, time.perf_counter() - began)
print(json.dumps({"kernel_rate": best, "episode_wall": fastest}))
"""


def measure(tree: Path) -> dict[str, float]:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    out = subprocess.run(
        [sys.executable, "-c", PROBE], env=env, cwd=tree, capture_output=True, text=True,
        check=True,
    )  # fmt: skip
    figures: dict[str, float] = json.loads(out.stdout.strip().splitlines()[-1])
    return figures


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("other", type=Path, help="a checkout of the commit to compare with")
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args(argv)
    here: list[dict[str, float]] = []
    other: list[dict[str, float]] = []
    for i in range(args.rounds):
        other.append(measure(args.other))
        here.append(measure(HERE))
        print(
            f"round {i + 1}: kernel {here[-1]['kernel_rate']:,.0f} vs "
            f"{other[-1]['kernel_rate']:,.0f} evaluations/s; episode "
            f"{here[-1]['episode_wall']:.4f} vs {other[-1]['episode_wall']:.4f} s"
        )
    kernel = max(h["kernel_rate"] for h in here) / max(o["kernel_rate"] for o in other)
    wall = min(o["episode_wall"] for o in other) / min(h["episode_wall"] for h in here)
    print(f"this tree / {args.other}: greedy kernel throughput x{kernel:.3f}, ", end="")
    print(f"episode speed x{wall:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
