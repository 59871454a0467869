"""Accuracy of the kNN improvement predictor on held-out scenarios, by p(b) set and k.

Usage: ``.venv/bin/python benchmarks/predictor_accuracy.py [--workers N] [--quick]``

The default learning grid's scenarios are split at random (seeded) into 80 % for training and
20 % held out. The training nodes go through the same thinning as the shipped data set; every
sampled node of the held-out scenarios is predicted (predictions clipped to [0, dC_ub], as the
planner uses them). Prints R^2 and MAE [s] per p(b) set for k = 1, 3, 5, 10, as a Markdown table.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from pacexec._planning.learning.learn import DEFAULT_GRID, QUICK_GRID, collect, thin
from pacexec._planning.predictor import N_P_BINS, DataSet, KnnPredictor, p_bin

KS = (1, 3, 5, 10)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args(argv)
    grid = QUICK_GRID if args.quick else DEFAULT_GRID
    scenarios = collect(grid, workers=args.workers)
    rng = np.random.default_rng(7)
    held = np.zeros(len(scenarios), dtype=bool)
    held[rng.choice(len(scenarios), max(1, len(scenarios) // 5), replace=False)] = True
    train = thin(
        DataSet.concat([s for s, h in zip(scenarios, held, strict=True) if not h], {}), grid
    )
    test = DataSet.concat([s for s, h in zip(scenarios, held, strict=True) if h], {})
    print(
        f"{len(scenarios)} scenarios: {int((~held).sum())} for training ({len(train)} nodes "
        f"after thinning), {int(held.sum())} held out ({len(test)} nodes)\n"
    )
    bins = p_bin(test.p)
    header = "| p(b) set | held-out nodes | " + " | ".join(f"R² k={k} | MAE k={k}" for k in KS)
    print(header + " |")
    print("|" + "---|" * (2 + 2 * len(KS)))
    preds = {k: KnnPredictor(train, k=k).predict(test.dc_ub, test.sigma2, test.p) for k in KS}
    rows = [*range(N_P_BINS), None]
    for b in rows:
        sel = np.ones(len(test), dtype=bool) if b is None else bins == b
        label = "all" if b is None else f"[{b / 10:.1f}, {(b + 1) / 10:.1f})"
        if not sel.any():
            print(f"| {label} | 0 |" + " - | - |" * len(KS))
            continue
        y = test.improvement[sel]
        cells = []
        for k in KS:
            err = preds[k][sel] - y
            ss_tot = float(np.sum((y - y.mean()) ** 2))
            r2 = 1.0 - float(np.sum(err**2)) / ss_tot if ss_tot > 0 else float("nan")
            cells.append(f"{r2:.3f} | {float(np.mean(np.abs(err))):.4f}")
        print(f"| {label} | {int(sel.sum())} | " + " | ".join(cells) + " |")
    mean_y = float(np.mean(test.improvement))
    print(f"\nmean actual improvement of the held-out nodes: {mean_y:.4f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
