"""Held-out accuracy of the improvement predictor on 2-D maps: relearned on maps vs the shipped one.

Usage: ``.venv/bin/python benchmarks/predictor_accuracy2d.py [--train N] [--held N] [--quick]
[--save FILE]``

A :class:`~pacexec._planning.learning.family2d.MapFamily` over the single-gate shipped maps
(``scenarios/maps/{office,corner,corridor2d}.yaml`` and the forced-look
``benchmarks/scenarios/{office,corner}_look.yaml``) draws ``--train`` maps (seed 2026) to learn
from, thinned as ``pacexec learn`` thins (so ``--save`` writes the very data set of
``pacexec learn --maps N --seed 2026`` over the same scenarios), and ``--held`` other maps
(seed 2027) held out. Three held-out sets are predicted, every sampled node of theirs:

- *family*: the held-out draws;
- *shipped maps*: the five base scenarios themselves, unvaried, at p 0.1, 0.25, 0.4, 0.8
  (lattice 0.5 m);
- *leave one layout out*: for each layout (office, corner, corridor2d), the training maps of
  that layout, predicted by a data set learned on the training maps of the other layouts.

Each is predicted by the data set learned on maps and by the shipped 1-D data set, both
queried as the forest queries them on a map (in the corridor's time unit; the nodes are
recorded in it). Prints R^2 and MAE [corridor s] at k = 5 per p(b) set, and the CPU time.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from pacexec._edges.scenario import load_scenario
from pacexec._planning.learning.family2d import MapFamily, MapScenario
from pacexec._planning.learning.learn import collect, solve_scenario, thin
from pacexec._planning.learning.shipped import default_predictor
from pacexec._planning.predictor import N_P_BINS, DataSet, KnnPredictor, p_bin

ROOT = Path(__file__).resolve().parents[1]
BASES = (
    ROOT / "scenarios" / "maps" / "office.yaml",
    ROOT / "scenarios" / "maps" / "corner.yaml",
    ROOT / "scenarios" / "maps" / "corridor2d.yaml",
    ROOT / "benchmarks" / "scenarios" / "office_look.yaml",
    ROOT / "benchmarks" / "scenarios" / "corner_look.yaml",
)
#: The layout of each base (leave-one-layout-out groups).
LAYOUT = ("office", "corner", "corridor2d", "office", "corner")
PS = (0.1, 0.25, 0.4, 0.8)
TRAIN_SEED = 2026
HELD_SEED = 2027


def r2_mae(pred: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    err = pred - y
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(np.sum(err**2)) / ss_tot if ss_tot > 0 else float("nan")
    return r2, float(np.mean(np.abs(err)))


def table(test: DataSet, predictors: dict[str, KnnPredictor]) -> list[str]:
    """Markdown rows: per p(b) set and overall, R^2 and MAE of each predictor."""
    preds = {n: p.predict(test.dc_ub, test.sigma2, test.p) for n, p in predictors.items()}
    head = "| p(b) set | nodes | " + " | ".join(f"R² {n} | MAE {n}" for n in predictors) + " |"
    rows = [head, "|" + "---|" * (2 + 2 * len(predictors))]
    bins = p_bin(test.p)
    for b in [*range(N_P_BINS), None]:
        sel = np.ones(len(test), dtype=bool) if b is None else bins == b
        label = "all" if b is None else f"[{b / 10:.1f}, {(b + 1) / 10:.1f})"
        if not sel.any():
            continue
        cells = []
        for name in predictors:
            r2, mae = r2_mae(preds[name][sel], test.improvement[sel])
            cells.append(f"{r2:.3f} | {mae:.4f}")
        rows.append(f"| {label} | {int(sel.sum())} | " + " | ".join(cells) + " |")
    return rows


def shipped_maps(family: MapFamily) -> DataSet:
    """Every sampled node of the unvaried base maps at each p of :data:`PS`."""
    parts = []
    for i, base in enumerate(family.bases):
        for j, p in enumerate(PS):
            section = json.loads(base)
            gate = dict(section["gates"][0])
            gate.pop("mu0", None)
            gate["p_passable"] = p
            section["gates"] = [gate]
            scenario = MapScenario(json.dumps(section, sort_keys=True), 0.5, i)
            world, origin, scale = scenario.build()
            parts.append(
                solve_scenario(world, origin, family, 10_000 + 10 * i + j, time_scale=scale)
            )
    return DataSet.concat(parts, {})


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--train", type=int, default=240)
    parser.add_argument("--held", type=int, default=60)
    parser.add_argument("--quick", action="store_true", help="10 + 5 maps")
    parser.add_argument("--save", type=Path, help="write the learned data set here")
    parser.add_argument("--workers", type=int, default=1)
    args = parser.parse_args(argv)
    n_train, n_held = (10, 5) if args.quick else (args.train, args.held)
    cpu0 = time.process_time()
    sections = [load_scenario(p).world2d for p in BASES]
    assert all(s is not None for s in sections)
    train_family = MapFamily.of(
        [s for s in sections if s is not None], n_maps=n_train, seed=TRAIN_SEED
    )
    held_family = MapFamily(train_family.bases, n_maps=n_held, seed=HELD_SEED)
    train_parts = collect(train_family, workers=args.workers)
    train = thin(DataSet.concat(train_parts, train_family.to_dict()), train_family)
    cpu_train = time.process_time() - cpu0
    held = DataSet.concat(collect(held_family, workers=args.workers), {})
    maps = shipped_maps(train_family)
    cpu_held = time.process_time() - cpu0 - cpu_train
    if args.save is not None:
        train.save(args.save)
    counts = np.bincount(p_bin(train.p), minlength=N_P_BINS).tolist()
    print(
        f"training: {n_train} maps (seed {TRAIN_SEED}), {len(train)} nodes after thinning "
        f"(per p(b) set {counts}), {cpu_train:.0f} s CPU; held out: {n_held} maps (seed "
        f"{HELD_SEED}), {len(held)} nodes, and the 5 base maps at p {PS}: {len(maps)} nodes, "
        f"{cpu_held:.0f} s CPU\n"
    )
    shipped = default_predictor()
    predictors = {"maps": KnnPredictor(train), "shipped 1-D": shipped}
    print("Held-out family (other draws of the same family):\n")
    print("\n".join(table(held, predictors)))
    print("\nThe shipped maps, unvaried, at p 0.1, 0.25, 0.4, 0.8:\n")
    print("\n".join(table(maps, predictors)))
    scenarios = train_family.scenarios()
    print("\nLeave one layout out (learned on the other layouts' training maps), overall:\n")
    print("| held-out layout | nodes | R² maps | MAE maps | R² shipped 1-D | MAE shipped 1-D |")
    print("|---|---|---|---|---|---|")
    for layout in dict.fromkeys(LAYOUT):
        out = [LAYOUT[s.base] == layout for s in scenarios]
        rest = thin(
            DataSet.concat([d for d, o in zip(train_parts, out, strict=True) if not o], {}),
            train_family,
        )
        test = DataSet.concat([d for d, o in zip(train_parts, out, strict=True) if o], {})
        r2_a, mae_a = r2_mae(
            KnnPredictor(rest).predict(test.dc_ub, test.sigma2, test.p), test.improvement
        )
        r2_b, mae_b = r2_mae(shipped.predict(test.dc_ub, test.sigma2, test.p), test.improvement)
        print(f"| {layout} | {len(test)} | {r2_a:.3f} | {mae_a:.4f} | {r2_b:.3f} | {mae_b:.4f} |")
    print(
        f"\nmean actual improvement: held-out family {float(np.mean(held.improvement)):.4f}, "
        f"shipped maps {float(np.mean(maps.improvement)):.4f} [corridor s]; "
        f"CPU {time.process_time() - cpu0:.0f} s in all"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
