"""What each of `hiding`'s levers buys in 2-D, for the strict criterion and for expected gain
(issue 19).

Run it as ``python benchmarks/levers2d.py`` (``--help`` for the options). For each map and p it
samples N worlds (seeds 0..N-1, the same for every strategy) and runs ``sequential`` and, for
each of the two criteria, three strategies (``criteria2d.strategies``):

- ``/whole``: no lever, whole cycles as the paper's ``parallel`` (its commitment criterion);
- ``/sliced``: lever 1 alone, the sliced first cycle and sliced refinement (the built-in
  ``sliced``), nothing prepared while acting;
- both levers: ``hiding`` itself (planning while acting on top: ``strict``,
  ``expected-gain``).

It prints, per map, p and criterion, the mean mission and idle times of the three and the paired
savings with their 95 % half-widths (t, n - 1 degrees of freedom): lever 1, ``/whole`` -
``/sliced``; lever 2 on lever 1, ``/sliced`` - both; both levers, ``/whole`` - both. Writes the
table as a CSV (``--csv``).
"""

from __future__ import annotations

import argparse
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from _common import half_width, machine, print_cost, write_rows
from criteria2d import MAPS, run_world

ROOT = Path(__file__).resolve().parents[1]
CRITERIA = ["strict", "expected-gain"]
NAMES = [
    "sequential",
    *CRITERIA,
    *(f"{c}/{lever}" for c in CRITERIA for lever in ("whole", "sliced")),
]


def one_world(args: tuple[str, float, int]) -> list[tuple[float, ...]]:
    path, p, seed = args
    return run_world(path, p, seed, NAMES)


def rows_of(name: str, p: float, data: np.ndarray) -> list[dict[str, float | str]]:
    """One row a criterion; ``data`` is (N, len(NAMES), criteria2d.FIELDS)."""
    rows: list[dict[str, float | str]] = []
    for criterion in CRITERIA:
        both = data[:, NAMES.index(criterion), :]
        whole = data[:, NAMES.index(f"{criterion}/whole"), :]
        sliced = data[:, NAMES.index(f"{criterion}/sliced"), :]
        row: dict[str, float | str] = {"map": name, "p": p, "criterion": criterion,
                                       "n": len(data)}  # fmt: skip
        for label, runs in (("whole", whole), ("sliced", sliced), ("both", both)):
            row[f"{label}_mission"] = float(runs[:, 0].mean())
            row[f"{label}_idle"] = float(runs[:, 1].mean())
        for label, a, b in (("lever1", whole, sliced), ("lever2", sliced, both),
                            ("levers", whole, both)):  # fmt: skip
            row[label] = float((a[:, 0] - b[:, 0]).mean())
            row[f"{label}_hw"] = half_width(a[:, 0] - b[:, 0])
        rows.append(row)
    return rows


def show(rows: list[dict[str, float | str]]) -> None:
    print("\n| map | p | criterion | mission: whole / sliced / both [s] | idle: whole / sliced / "
          "both [s] | lever 1 [s] | lever 2 on lever 1 [s] | both levers [s] |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:

        def cell(key: str, r: dict[str, float | str] = r) -> str:
            mean, hw = float(r[key]), float(r[f"{key}_hw"])
            return f"{mean:+.2f} ± {hw:.2f}{'*' if abs(mean) > hw else ''}"

        times = " / ".join(f"{float(r[f'{k}_mission']):.2f}" for k in ("whole", "sliced", "both"))
        idle = " / ".join(f"{float(r[f'{k}_idle']):.2f}" for k in ("whole", "sliced", "both"))
        print(f"| {r['map']} | {float(r['p']):g} | {r['criterion']} | {times} | {idle} | "
              f"{cell('lever1')} | {cell('lever2')} | {cell('levers')} |")  # fmt: skip


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--maps", nargs="+", default=["office", "corner"], choices=list(MAPS))
    parser.add_argument("--p", type=float, nargs="+", default=[0.1, 0.3, 0.5, 0.7, 0.9])
    parser.add_argument("--samples", type=int, default=100)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--csv", type=Path, default=ROOT / "benchmarks/figures/levers2d.csv")
    args = parser.parse_args()
    print(f"machine: {machine()}")
    print(f"N = {args.samples} worlds per map and p (seeds 0..N-1), p {args.p}; * = beyond the CI")
    began, cpu = time.perf_counter(), time.process_time()
    rows: list[dict[str, float | str]] = []
    with ProcessPoolExecutor(args.workers) as pool:
        for name in args.maps:
            for p in args.p:
                tasks = [(str(MAPS[name]), p, seed) for seed in range(args.samples)]
                data = np.asarray(list(pool.map(one_world, tasks)), dtype=np.float64)
                rows += rows_of(name, p, data)
                print(f"  {name} p {p:g}: done", flush=True)
    show(rows)
    write_rows(args.csv, rows)
    print(f"\nwrote {args.csv}")
    print_cost(began, cpu)
    return 0


if __name__ == "__main__":
    sys.exit(main())
