"""The paper's Fig. 12 and the distance from the limit: two sweeps over p, as Markdown tables.

Usage: ``.venv/bin/python benchmarks/fig12.py [--samples 500] [--workers N]``

Runs, as ``python -m pacexec sweep`` does (and resumably, in ``benchmarks/out/``)::

    python -m pacexec sweep scenarios/default.yaml --p 0.05:0.95:0.05 --samples 500 --seed 0 \\
        --out benchmarks/out/fig12 --csv benchmarks/figures/fig12.csv \\
        --plot benchmarks/figures/fig12.png
    python -m pacexec sweep benchmarks/scenarios/fast_planner.yaml ... (the same, tau 0.005) \\
        --out benchmarks/out/fig12_fast --csv .../fig12_fast_planner.csv --plot ....png

and prints for each the per-p table (the paired saving of parallel over sequential, and every
strategy's mean mission time over the optimal reference, control-variate means, 95 % CIs).

Checks, on each sweep:

1. the paper's statement: the saving is small near p = 0 and 1 and largest in the middle (the
   largest mean saving lies at 0.3 <= p <= 0.7 and its interval excludes 0);
2. the parallel method is never significantly slower than the sequential one (no p with a
   saving whose whole 95 % interval is below 0).

Exits 1 when a check fails on the scenario as shipped (``default.yaml``); the fast planner's
checks are reported.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from _common import machine

from pacexec import load_scenario
from pacexec._edges.sweep import (
    SweepPoint,
    SweepSpec,
    parse_p_range,
    plot_saving,
    process_pool_runner,
    run_sweep,
    write_csv,
)

ROOT = Path(__file__).resolve().parent.parent
SWEEPS = (
    ("default.yaml (tau 0.05)", ROOT / "scenarios" / "default.yaml", "fig12"),
    ("fast_planner.yaml (tau 0.005)", ROOT / "benchmarks" / "scenarios" / "fast_planner.yaml",
     "fig12_fast_planner"),
)  # fmt: skip


def table(points: list[SweepPoint], strategies: tuple[str, ...]) -> str:
    head = "| p | optimal [s] | saved seq − par [s] | " + " | ".join(
        f"{s} / opt" for s in strategies
    )
    lines = [head + " |", "|" + "---|" * (3 + len(strategies))]
    for pt in points:
        saved = pt.saved
        assert saved is not None
        ratios = " | ".join(
            f"{r.mean:.3f} ± {r.half_width:.3f}"
            for r in (pt.ratio_to_optimal(s) for s in strategies)
        )
        lines.append(
            f"| {pt.p:g} | {pt.optimal_cost:.2f} | {saved.mean:+.2f} ± {saved.half_width:.2f} | "
            f"{ratios} |"
        )
    return "\n".join(lines)


def checks(points: list[SweepPoint]) -> list[tuple[str, bool, str]]:
    saved = [(pt.p, pt.saved) for pt in points if pt.saved is not None]
    p_best, best = max(saved, key=lambda item: item[1].mean)
    losing = [p for p, s in saved if s.mean + s.half_width < 0.0]
    return [
        (
            "saving largest in the middle (paper)",
            0.3 <= p_best <= 0.7 and best.mean - best.half_width > 0.0,
            f"largest {best.mean:+.2f} ± {best.half_width:.2f} s at p = {p_best:g}",
        ),
        (
            "parallel never significantly slower",
            not losing,
            "slower at p = " + ", ".join(f"{p:g}" for p in losing) if losing else "nowhere",
        ),
    ]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=500)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, help="local processes (default: every core)")
    args = parser.parse_args(argv)
    figures = ROOT / "benchmarks" / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    print(f"Fig. 12: N = {args.samples} worlds per p, seed {args.seed}; {machine()}\n")
    failures = 0
    for index, (label, path, stem) in enumerate(SWEEPS):
        spec = SweepSpec(
            load_scenario(path), parse_p_range("0.05:0.95:0.05"), args.samples, seed=args.seed
        )
        out = ROOT / "benchmarks" / "out" / stem.replace("_planner", "")
        done = run_sweep(spec, out=out, runner=process_pool_runner(args.workers))
        write_csv(done.points, spec.strategies, figures / f"{stem}.csv")
        plot_saving(
            done.points,
            figures / f"{stem}.png",
            title=f"{path.name}: N = {args.samples} worlds per p, seed {args.seed}",
        )
        print(f"### {label}: {done.ran} tasks run, {done.resumed} resumed from {out}\n")
        print(table(done.points, spec.strategies) + "\n")
        for what, ok, detail in checks(done.points):
            print(f"- {what}: {'yes' if ok else 'NO'} ({detail})")
            failures += int(not ok and index == 0)
        print()
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
