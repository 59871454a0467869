"""The paper's Fig. 12 and the distance from the limit: three sweeps over p, as Markdown tables.

Usage: ``.venv/bin/python benchmarks/fig12.py [--samples 500] [--oracle-samples 500]
[--workers N]``

Runs (or resumes, in ``benchmarks/out/``) the three sweeps that ``benchmarks/RESULTS.md``
records, each the same as a ``python -m pacexec sweep`` command::

    python -m pacexec sweep scenarios/p040.yaml --p 0.05:0.95:0.05 --samples 500 --seed 0 \\
        --strategies parallel sequential naive hiding sliced prepared sliced-nearest goodwin \\
        --out benchmarks/out/hiding --csv benchmarks/figures/hiding.csv \\
        --plot benchmarks/figures/hiding.png
    python -m pacexec sweep benchmarks/scenarios/fast_planner.yaml ... (the same, tau 0.005) \\
        --strategies parallel sequential naive hiding --out benchmarks/out/fig12_fast \\
        --csv benchmarks/figures/fig12_fast_planner.csv \\
        --plot benchmarks/figures/fig12_fast_planner.png
    python -m pacexec sweep scenarios/p040.yaml ... --strategies oracle \\
        --out benchmarks/out/fig12_oracle

The oracle (planning free: it refines every episode to exhaustion) has a sweep of its own,
over the first ``--oracle-samples`` worlds of each p: it is the costly one (2.5 s of real
computation a mission at p 0.05, where missions have many episodes, far less above; about
15 min for 500 worlds a p on 2 workers), and its missions do not depend on tau (nothing is
charged), so one sweep serves both planning speeds. The three sweeps meet the same worlds
(common random numbers: same seed; the oracle's worlds are the first of the others').

Prints one table (per p: the paired saving of parallel over sequential, and every strategy's
mean mission time over the optimal reference, stratified means, 95 % CIs, at both speeds)
and the checks, on each speed:

1. the paper's statement: the saving is small near p = 0 and 1 and largest in the middle (the
   largest mean saving lies at 0.3 <= p <= 0.7 and its interval excludes 0);
2. the parallel method is never significantly slower than the sequential one (no p with a
   saving whose whole 95 % interval is below 0).

Exits 1 when a check fails on the scenario as shipped (``p040.yaml``); the fast planner's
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
DEFAULT = ROOT / "scenarios" / "p040.yaml"
FAST = ROOT / "benchmarks" / "scenarios" / "fast_planner.yaml"
EVERY = ("parallel", "sequential", "naive", "hiding", "sliced", "prepared", "sliced-nearest",
         "goodwin")  # fmt: skip
SWEEPS = (
    # (name, scenario, strategies, store, figure stem or None)
    ("tau 0.05", DEFAULT, EVERY, "hiding", "hiding"),
    ("tau 0.005", FAST, ("parallel", "sequential", "naive", "hiding"), "fig12_fast",
     "fig12_fast_planner"),
    ("oracle", DEFAULT, ("oracle",), "fig12_oracle", None),
)  # fmt: skip
SHOWN = ("parallel", "sequential", "hiding")


def cell(pt: SweepPoint, strategy: str) -> str:
    r = pt.ratio_to_optimal(strategy)
    return f"{r.mean:.3f} ± {r.half_width:.3f}"


def table(shipped: list[SweepPoint], fast: list[SweepPoint], oracle: list[SweepPoint]) -> str:
    head = (
        "| p | optimal [s] | **tau 0.05**: saved seq − par [s] | "
        + " | ".join(f"{s} / opt" for s in SHOWN)
        + " | oracle / opt | **tau 0.005**: saved [s] | "
        + " | ".join(f"{s} / opt" for s in SHOWN)
        + " |"
    )
    lines = [head, "|" + "---|" * (5 + 2 * len(SHOWN))]
    for a, b, o in zip(shipped, fast, oracle, strict=True):
        assert a.saved is not None
        assert b.saved is not None
        lines.append(
            f"| {a.p:g} | {a.optimal_cost:.2f} | {a.saved.mean:+.2f} ± {a.saved.half_width:.2f} | "
            + " | ".join(cell(a, s) for s in SHOWN)
            + f" | {cell(o, 'oracle')} | {b.saved.mean:+.2f} ± {b.saved.half_width:.2f} | "
            + " | ".join(cell(b, s) for s in SHOWN)
            + " |"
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
    parser.add_argument("--oracle-samples", type=int, default=500)
    parser.add_argument("--workers", type=int, help="local processes (default: every core)")
    args = parser.parse_args(argv)
    figures = ROOT / "benchmarks" / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    print(f"Fig. 12: N = {args.samples} worlds per p ({args.oracle_samples} for the oracle), "
          f"seed {args.seed}; {machine()}\n")  # fmt: skip
    points: dict[str, list[SweepPoint]] = {}
    for name, path, strategies, store, stem in SWEEPS:
        spec = SweepSpec(
            load_scenario(path),
            parse_p_range("0.05:0.95:0.05"),
            args.oracle_samples if strategies == ("oracle",) else args.samples,
            seed=args.seed,
            strategies=strategies,
        )
        out = ROOT / "benchmarks" / "out" / store
        done = run_sweep(spec, out=out, runner=process_pool_runner(args.workers))
        if stem is not None:
            write_csv(done.points, spec.strategies, figures / f"{stem}.csv")
            plot_saving(
                done.points,
                figures / f"{stem}.png",
                title=f"{path.name}: N = {args.samples} worlds per p, seed {args.seed}",
            )
        print(f"- {name}: {done.ran} tasks run, {done.resumed} resumed from {out}")
        points[name] = done.points
    print()
    print(table(points["tau 0.05"], points["tau 0.005"], points["oracle"]) + "\n")
    failures = 0
    for name in ("tau 0.05", "tau 0.005"):
        for what, ok, detail in checks(points[name]):
            print(f"- {name}: {what}: {'yes' if ok else 'NO'} ({detail})")
            failures += int(not ok and name == "tau 0.05")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
