"""Regime map: the time saved over the sequential method across p x planning speed (tau).

Usage: ``.venv/bin/python benchmarks/regime_map.py [--samples 200] [--workers 2]
[--tau 0.0005 0.001 0.002 0.005 0.01 0.02 0.05 0.1] [--p 0.05:0.95:0.1]
[--strategies parallel sequential hiding] [--scenario FILE]``

For every tau, one sweep of the scenario (default ``scenarios/p040.yaml``; a ``world2d:`` map
works too, its optimum the 2-D reference) with that tau (``pacexec sweep``'s
machinery: common random numbers, the same worlds at every tau and p, resumable in
``benchmarks/out/regime/tau_<tau>``), then, per (tau, p), the paired saving
``sequential - strategy`` with its 95 % CI and every strategy's ratio to the optimal reference
and mean idle time. Writes ``benchmarks/figures/regime_map.csv`` (one row per tau, p) and
``benchmarks/figures/regime_map.png`` (one heatmap per strategy but sequential: the mean
saving, cells whose interval excludes 0 marked with a dot), and prints the tables as Markdown.
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path

from _common import machine, save_png

from pacexec import load_scenario
from pacexec._edges.scenario import Scenario
from pacexec._edges.sweep import (
    SweepPoint,
    SweepSpec,
    parse_p_range,
    process_pool_runner,
    run_sweep,
)

ROOT = Path(__file__).resolve().parent.parent
TAUS = (0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1)


def with_tau(scenario: Scenario, tau: float) -> Scenario:
    """The scenario with the planner's tau (a planner setting, not the world's)."""
    planner = scenario.planner.model_dump()
    planner.update(tau=tau)
    return scenario.with_overrides(planner=planner)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=200)
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--tau", type=float, nargs="+", default=list(TAUS))
    parser.add_argument("--p", default="0.05:0.95:0.1")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--scenario", default=str(ROOT / "scenarios" / "p040.yaml"))
    parser.add_argument("--strategies", nargs="+", default=["parallel", "sequential", "hiding"])
    parser.add_argument("--out", default=str(ROOT / "benchmarks" / "out" / "regime"))
    parser.add_argument("--csv", default=str(ROOT / "benchmarks" / "figures" / "regime_map.csv"))
    parser.add_argument("--plot", default=str(ROOT / "benchmarks" / "figures" / "regime_map.png"))
    args = parser.parse_args(argv)
    strategies = tuple(args.strategies)
    if "sequential" not in strategies:
        parser.error("the map is of savings over sequential: include it")
    base = load_scenario(args.scenario)
    p_values = parse_p_range(args.p)
    runner = process_pool_runner(args.workers)
    print(f"regime map: {machine()}; N = {args.samples}, seed {args.seed}")
    grid: dict[float, list[SweepPoint]] = {}
    began = time.perf_counter()
    for tau in args.tau:
        spec = SweepSpec(
            scenario=with_tau(base, tau),
            p_values=p_values,
            samples=args.samples,
            seed=args.seed,
            strategies=strategies,
        )
        t0 = time.perf_counter()
        done = run_sweep(spec, out=Path(args.out) / f"tau_{tau:g}", runner=runner)
        grid[tau] = done.points
        print(f"tau {tau:g}: {done.ran} tasks run, {done.resumed} resumed, "
              f"{time.perf_counter() - t0:.0f} s", file=sys.stderr)  # fmt: skip
    print(f"{time.perf_counter() - began:.0f} s in all\n")
    others = [s for s in strategies if s != "sequential"]
    write_table(grid, others, strategies, Path(args.csv))
    for s in others:
        print(f"\n**{s}**: saved over sequential [s] (paired mean ± 95 % CI); * = beyond CI\n")
        print("| tau \\ p | " + " | ".join(f"{p:g}" for p in p_values) + " |")
        print("|---|" + "---|" * len(p_values))
        for tau, points in grid.items():
            cells = []
            for pt in points:
                v = pt.saved_vs_sequential[s]
                star = "*" if abs(v.mean) > v.half_width else ""
                cells.append(f"{v.mean:+.2f} ± {v.half_width:.2f}{star}")
            print(f"| {tau:g} | " + " | ".join(cells) + " |")
    print("\nratio to the optimal reference (controlled mean) and mean idle [s]\n")
    print("| tau | p | " + " | ".join(f"{s} / opt | {s} idle" for s in strategies) + " |")
    print("|---|---|" + "---|---|" * len(strategies))
    for tau, points in grid.items():
        for pt in points:
            cells = [
                f"{pt.ratio_to_optimal(s).mean:.3f} | {pt.idle[s].mean:.2f}" for s in strategies
            ]
            print(f"| {tau:g} | {pt.p:g} | " + " | ".join(cells) + " |")
    plot(grid, others, p_values, Path(args.plot))
    return 0


def write_table(
    grid: dict[float, list[SweepPoint]],
    others: list[str],
    strategies: tuple[str, ...],
    path: Path,
) -> None:
    header = ["tau", "p", "samples", "optimal_cost"]
    for s in others:
        header += [f"{s}_saved_vs_seq", f"{s}_saved_vs_seq_ci95"]
    for s in strategies:
        header += [f"{s}_ratio", f"{s}_ratio_ci95", f"{s}_idle"]
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(header)
        for tau, points in grid.items():
            for pt in points:
                row: list[object] = [f"{tau:g}", f"{pt.p:g}", pt.n, f"{pt.optimal_cost:.6f}"]
                for s in others:
                    v = pt.saved_vs_sequential[s]
                    row += [f"{v.mean:.6f}", f"{v.half_width:.6f}"]
                for s in strategies:
                    r = pt.ratio_to_optimal(s)
                    row += [f"{r.mean:.6f}", f"{r.half_width:.6f}", f"{pt.idle[s].mean:.6f}"]
                writer.writerow(row)


def plot(
    grid: dict[float, list[SweepPoint]], others: list[str], p_values: tuple[float, ...], path: Path
) -> None:
    import matplotlib.figure

    fig = matplotlib.figure.Figure(figsize=(5.2 * len(others), 4.2), layout="constrained")
    axes = fig.subplots(1, len(others), squeeze=False)[0]
    taus = list(grid)
    for ax, s in zip(axes, others, strict=True):
        values = [[pt.saved_vs_sequential[s].mean for pt in grid[tau]] for tau in taus]
        image = ax.imshow(values, aspect="auto", origin="lower", cmap="viridis")
        for i, tau in enumerate(taus):
            for j, pt in enumerate(grid[tau]):
                v = pt.saved_vs_sequential[s]
                mark = "•" if abs(v.mean) > v.half_width else ""
                ax.text(j, i, f"{v.mean:.1f}{mark}", ha="center", va="center", fontsize=6.5,
                        color="w" if v.mean < 0.5 * max(map(max, values)) else "k")  # fmt: skip
        ax.set_xticks(range(len(p_values)), [f"{p:g}" for p in p_values], fontsize=7)
        ax.set_yticks(range(len(taus)), [f"{t:g}" for t in taus], fontsize=7)
        ax.set(xlabel="initial p_passable", ylabel="tau [s per evaluation]")
        ax.set_title(f"sequential − {s} [s] (• beyond 95 % CI)", fontsize=9)
        fig.colorbar(image, ax=ax, shrink=0.85)
    save_png(fig, path)


if __name__ == "__main__":
    sys.exit(main())
