"""Two sweep stores of the same worlds, one strategy, paired world by world.

Usage: ``python benchmarks/paired_stores.py A_DIR B_DIR [--strategy hiding] [--names A B]``

Each DIR is a ``pacexec sweep --out`` folder (its ``results.jsonl``). Two sweeps with the same
scenario world, ``--seed`` and ``--samples`` meet the same worlds (common random numbers): this
checks that they did (the same mission seed and true width at every (p, sample)) and prints,
per p, each one's mean mission time and idle time of ``--strategy`` and the paired difference
A - B with its 95 % half-width (t, n - 1 degrees of freedom), and how many worlds differ at
all. A sweep's own tables pair each strategy with `sequential` only; this pairs two settings
of one strategy, say ``--consistency expected-gain`` against the strict criterion.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
from _common import paired_cell

Row = tuple[float, float]  # (mission time, idle time)


def read_store(folder: Path, strategy: str) -> dict[tuple[float, int], tuple[int, float, Row]]:
    """(p, sample) -> (mission seed, true width, (mission time, idle time)) of ``strategy``."""
    out: dict[tuple[float, int], tuple[int, float, Row]] = {}
    with (folder / "results.jsonl").open(encoding="utf-8") as lines:
        for line in lines:
            record = json.loads(line)
            missions = [m for m in record["missions"] if m["strategy"] == strategy]
            if not missions:
                raise SystemExit(f"{folder}: no {strategy!r} mission at p {record['p']}")
            m = missions[0]
            key = (float(record["p"]), int(record["sample"]))
            width = float(record["true_width"])
            out[key] = (int(record["mission_seed"]), width, (m["mission_time"], m["idle_time"]))
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("a", type=Path, help="the first sweep's --out folder")
    parser.add_argument("b", type=Path, help="the second sweep's --out folder")
    parser.add_argument("--strategy", default="hiding")
    parser.add_argument("--names", nargs=2, default=["A", "B"], metavar=("A", "B"))
    args = parser.parse_args(argv)
    a, b = read_store(args.a, args.strategy), read_store(args.b, args.strategy)
    common = sorted(set(a) & set(b))
    if not common:
        print("the two stores share no (p, sample)", file=sys.stderr)
        return 2
    by_p: dict[float, list[tuple[Row, Row]]] = defaultdict(list)
    for key in common:
        (seed_a, width_a, row_a), (seed_b, width_b, row_b) = a[key], b[key]
        if (seed_a, width_a) != (seed_b, width_b):
            print(f"p {key[0]:g}, sample {key[1]}: the stores met other worlds", file=sys.stderr)
            return 2
        by_p[key[0]].append((row_a, row_b))
    name_a, name_b = args.names
    print(f"{args.strategy}: {name_a} ({args.a}) against {name_b} ({args.b}), paired by world\n")
    print(f"| p | n | {name_a} [s] | {name_b} [s] | {name_a} − {name_b} [s] | {name_a} idle [s] "
          f"| {name_b} idle [s] | worlds that differ |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|")
    for p, pairs in sorted(by_p.items()):
        data = np.array([[*ra, *rb] for ra, rb in pairs], dtype=np.float64)
        diff = paired_cell(data[:, 0] - data[:, 2])
        differ = int(np.sum(np.abs(data[:, 0] - data[:, 2]) > 1e-9))
        means = [f"{data[:, k].mean():.2f}" for k in (0, 2)]
        idle = [f"{data[:, k].mean():.2f}" for k in (1, 3)]
        print(f"| {p:g} | {len(pairs)} | " + " | ".join([*means, diff, *idle, str(differ)]) + " |")
    print("\n(* the interval excludes 0; plain means of the missions, not stratified)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
