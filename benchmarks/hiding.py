"""Hiding planning behind acting (model page, section 7): every strategy over p, as Markdown.

Usage: ``.venv/bin/python benchmarks/hiding.py [--samples 500] [--workers 2] [--out DIR]
[--strategies NAME ...]``

Runs (or resumes from ``benchmarks/out/hiding``) the same sweep as::

    python -m pacexec sweep scenarios/p040.yaml --p 0.05:0.95:0.05 --samples 500 --seed 0 \\
        --workers 2 --out benchmarks/out/hiding --csv benchmarks/figures/hiding.csv \\
        --plot benchmarks/figures/hiding.png

(every built-in strategy, common random numbers) and prints, per p: each strategy's mean idle
time and ratio to the optimal reference; the paired saving of ``hiding`` over ``sequential``
and over ``parallel``; what each lever buys over ``parallel`` (paired, 95 % CI). Then checks
the issue's targets for ``hiding`` and exits 1 if one is missed:

1. mean idle <= 1.5 s at every p in [0.1, 0.95];
2. mean mission time <= 1.05 x optimal at every p in [0.1, 0.95];
3. saves over sequential beyond the 95 % CI at every p in [0.1, 0.9];
4. never slower than parallel beyond the 95 % CI.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from _common import machine

from pacexec import load_scenario
from pacexec._edges.sweep import (
    STRATEGY_NAMES,
    MeanCI,
    SweepSpec,
    TaskResult,
    parse_p_range,
    process_pool_runner,
    run_sweep,
)

ROOT = Path(__file__).resolve().parent.parent
LEVERS = (
    ("sliced-nearest", "lever 1, nearest first"),
    ("sliced", "lever 1, likely incumbent (coarse pass)"),
    ("prepared", "lever 2 on nearest-first slices"),
    ("hiding", "both levers"),
    ("goodwin", "Goodwin-style baseline"),
)


def paired(results: list[TaskResult], p: float, a: str, b: str) -> MeanCI:
    """a - b, paired by world, at p."""
    return MeanCI.of(
        r.mission(a).mission_time - r.mission(b).mission_time for r in results if r.p == p
    )


def fmt(v: MeanCI, star: bool = True) -> str:
    mark = "*" if star and abs(v.mean) > v.half_width else ""
    return f"{v.mean:+.2f} ± {v.half_width:.2f}{mark}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=500)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--strategies", nargs="+", default=list(STRATEGY_NAMES),
                        help="the strategies of the sweep (the store must match)")  # fmt: skip
    parser.add_argument("--out", default=str(ROOT / "benchmarks" / "out" / "hiding"),
                        help="the sweep's store (resumable)")  # fmt: skip
    args = parser.parse_args(argv)
    spec = SweepSpec(
        load_scenario(ROOT / "scenarios" / "p040.yaml"),
        parse_p_range("0.05:0.95:0.05"),
        args.samples,
        seed=args.seed,
        strategies=tuple(args.strategies),
    )
    done = run_sweep(spec, out=Path(args.out),
                     runner=process_pool_runner(args.workers))  # fmt: skip
    print(f"hiding: N = {args.samples} worlds per p, seed {args.seed}; {machine()}; "
          f"{done.ran} tasks run, {done.resumed} resumed\n")  # fmt: skip
    names = spec.strategies
    print("mean idle time [s] a mission\n")
    print("| p | " + " | ".join(names) + " |")
    print("|---|" + "---|" * len(names))
    for pt in done.points:
        print(f"| {pt.p:g} | " + " | ".join(f"{pt.idle[s].mean:.2f}" for s in names) + " |")
    print("\nmean mission time / optimal reference (controlled mean ± 95 % CI)\n")
    print("| p | optimal [s] | " + " | ".join(names) + " |")
    print("|---|---|" + "---|" * len(names))
    for pt in done.points:
        cells = []
        for s in names:
            r = pt.ratio_to_optimal(s)
            cells.append(f"{r.mean:.3f} ± {r.half_width:.3f}")
        print(f"| {pt.p:g} | {pt.optimal_cost:.2f} | " + " | ".join(cells) + " |")
    print("\nsaved [s], paired by world (mean ± 95 % CI; * beyond the CI)\n")
    head = "| p | sequential − parallel | sequential − hiding | parallel − hiding | "
    # the levers the sweep ran (a store of fewer strategies gives the columns it can)
    levers = [(s, what) for s, what in LEVERS if s not in ("hiding", "goodwin") and s in names]
    head += "".join(f"parallel − {s} ({what}) | " for s, what in levers)
    stacked = "sliced" in names
    head += "sliced − hiding (lever 2 on lever 1) |" if stacked else ""
    print(head.rstrip(" "))
    print("|---|" + "---|" * (3 + len(levers) + stacked))
    for pt in done.points:
        p, res = pt.p, done.results
        cells = [
            fmt(paired(res, p, "sequential", "parallel")),
            fmt(paired(res, p, "sequential", "hiding")),
            fmt(paired(res, p, "parallel", "hiding")),
            *(fmt(paired(res, p, "parallel", s)) for s, _ in levers),
            *([fmt(paired(res, p, "sliced", "hiding"))] if stacked else []),
        ]
        print(f"| {p:g} | " + " | ".join(cells) + " |")
    if "goodwin" in names:
        print("\nGoodwin-style baseline: sequential − goodwin [s]\n")
        print("| p | " + " | ".join(f"{pt.p:g}" for pt in done.points) + " |")
        print("|---|" + "---|" * len(done.points))
        print("| saved | " + " | ".join(
            fmt(paired(done.results, pt.p, "sequential", "goodwin")) for pt in done.points
        ) + " |")  # fmt: skip
    # the targets
    missed = []
    for pt in done.points:
        p = pt.p
        if 0.1 - 1e-9 <= p <= 0.95 + 1e-9:
            if pt.idle["hiding"].mean > 1.5:
                missed.append(f"idle {pt.idle['hiding'].mean:.2f} s > 1.5 s at p {p:g}")
            ratio = pt.ratio_to_optimal("hiding")
            if ratio.mean > 1.05:
                missed.append(f"ratio {ratio.mean:.3f} > 1.05 at p {p:g}")
        if 0.1 - 1e-9 <= p <= 0.9 + 1e-9:
            v = paired(done.results, p, "sequential", "hiding")
            if not v.mean - v.half_width > 0:
                missed.append(f"saving over sequential {fmt(v)} not beyond CI at p {p:g}")
        w = paired(done.results, p, "parallel", "hiding")
        if w.mean + w.half_width < 0:
            missed.append(f"slower than parallel {fmt(w)} at p {p:g}")
    print()
    for m in missed:
        print(f"MISSED: {m}")
    if not missed:
        print("every target met")
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
