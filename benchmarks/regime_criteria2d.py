"""Regime map of two consistency criteria on a map: p x planning speed (tau), paired (issue 19).

Run it as ``python benchmarks/regime_criteria2d.py`` (``--help`` for the options). For each
tau and p it samples N worlds of the map (seeds 0..N-1, the same at every tau: common random
numbers) and runs ``sequential`` and two strategies that are ``hiding`` with a consistency
criterion of ``criteria2d.py``: ``strict`` (``hiding`` itself) and ``expected-gain``
(:class:`pacexec.ExpectedGain`, its defaults). Per (tau, p) it prints and writes each
criterion's paired saving over ``sequential`` with its 95 % half-width (t, n - 1 degrees of
freedom), its ratio to the 2-D optimum (the stratified mean by the gate's truth, over the
optimum the map's forced-look sweep recorded: planning is free there, so it is the same at
every tau), its idle time and its heading reversals, and the paired difference
``strict - expected-gain``. The heatmaps: each criterion's saving over ``sequential``, and
what ``expected-gain`` saves over ``strict``; a dot marks a cell whose interval excludes 0.
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from _common import half_width, machine, print_cost, save_png, write_rows
from criteria2d import MAPS, recorded_optimum, run_world

from pacexec._edges.sweep.confidence import MeanCI

ROOT = Path(__file__).resolve().parents[1]
NAMES = ["sequential", "strict", "expected-gain"]
TAUS = (0.005, 0.01, 0.02, 0.05, 0.1)


def one_world(args: tuple[str, float, int, float]) -> list[tuple[float, ...]]:
    path, p, seed, tau = args
    return run_world(path, p, seed, NAMES, tau)


def rows_of(tau: float, p: float, best: float, data: np.ndarray) -> dict[str, float]:
    """One (tau, p) row; ``data`` is (N, len(NAMES), criteria2d.FIELDS)."""
    row: dict[str, float] = {"tau": tau, "p": p, "n": len(data), "optimum": best}
    base = data[:, 0, 0]
    passable = (data[:, 0, 5] > 0.5).tolist()
    for k, name in enumerate(NAMES):
        times = data[:, k, 0]
        strat = MeanCI.stratified(times.tolist(), passable, p)
        row[f"{name}_ratio"] = strat.mean / best
        row[f"{name}_idle"] = float(data[:, k, 1].mean())
        row[f"{name}_reversals"] = float(data[:, k, 2].mean())
        if k:
            row[f"{name}_saved"] = float((base - times).mean())
            row[f"{name}_saved_hw"] = half_width(base - times)
    gain = data[:, 1, 0] - data[:, 2, 0]
    row["gain_vs_strict"] = float(gain.mean())
    row["gain_vs_strict_hw"] = half_width(gain)
    return row


def read_rows(path: Path) -> list[dict[str, float]]:
    """The rows a run wrote to ``path`` (every field is a number)."""
    with path.open(newline="", encoding="utf-8") as source:
        return [{key: float(value) for key, value in row.items()} for row in csv.DictReader(source)]


def show(rows: list[dict[str, float]]) -> None:
    def cell(mean: float, hw: float) -> str:
        return f"{mean:+.2f} ± {hw:.2f}{'*' if abs(mean) > hw else ''}"

    ps = sorted({r["p"] for r in rows})
    taus = sorted({r["tau"] for r in rows})
    at = {(r["tau"], r["p"]): r for r in rows}
    for title, key in (
        ("strict: saved over sequential [s]", "strict_saved"),
        ("expected-gain: saved over sequential [s]", "expected-gain_saved"),
        ("expected-gain: saved over strict [s]", "gain_vs_strict"),
    ):
        print(f"\n**{title}** (paired mean ± 95 % CI; * = beyond the CI)\n")
        print("| tau \\ p | " + " | ".join(f"{p:g}" for p in ps) + " |")
        print("|---|" + "---|" * len(ps))
        for tau in taus:
            cells = [cell(at[(tau, p)][key], at[(tau, p)][f"{key}_hw"]) for p in ps]
            print(f"| {tau:g} | " + " | ".join(cells) + " |")
    print("\nratio to the 2-D optimum, idle [s] and heading reversals a mission\n")
    print("| tau | p | " + " | ".join(f"{n} / opt | {n} idle | {n} rev." for n in NAMES) + " |")
    print("|---|---|" + "---|---|---|" * len(NAMES))
    for tau in taus:
        for p in ps:
            r = at[(tau, p)]
            cells = [
                f"{r[f'{n}_ratio']:.3f} | {r[f'{n}_idle']:.2f} | {r[f'{n}_reversals']:.2f}"
                for n in NAMES
            ]
            print(f"| {tau:g} | {p:g} | " + " | ".join(cells) + " |")


def plot(rows: list[dict[str, float]], path: Path, name: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ps = sorted({r["p"] for r in rows})
    taus = sorted({r["tau"] for r in rows})
    at = {(r["tau"], r["p"]): r for r in rows}
    panels = [
        ("strict_saved", "strict: saved over sequential [s]"),
        ("expected-gain_saved", "expected-gain: saved over sequential [s]"),
        ("gain_vs_strict", "expected-gain: saved over strict [s]"),
    ]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for ax, (key, title) in zip(axes, panels, strict=True):
        grid = np.array([[at[(t, p)][key] for p in ps] for t in taus])
        image = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
        fig.colorbar(image, ax=ax)
        for i, t in enumerate(taus):
            for j, p in enumerate(ps):
                r = at[(t, p)]
                mark = "•" if abs(r[key]) > r[f"{key}_hw"] else ""
                ax.text(j, i, f"{r[key]:.1f}{mark}", ha="center", va="center", color="w",
                        fontsize=8)  # fmt: skip
        ax.set_xticks(range(len(ps)), [f"{p:g}" for p in ps])
        ax.set_yticks(range(len(taus)), [f"{t:g}" for t in taus])
        ax.set_xlabel("p (prior probability the gate is passable)")
        ax.set_ylabel("tau [s an evaluation]")
        ax.set_title(f"{name}: {title}", fontsize=9)
    fig.tight_layout()
    save_png(fig, path)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--map", default="office", choices=[m for m in MAPS if m != "corridor"])
    parser.add_argument("--tau", type=float, nargs="+", default=list(TAUS))
    parser.add_argument("--p", type=float, nargs="+", default=[0.1, 0.3, 0.5, 0.7, 0.9])
    parser.add_argument("--samples", type=int, default=200)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--csv", type=Path, default=None, help="default: figures/")
    parser.add_argument("--plot", type=Path, default=None, help="default: figures/")
    parser.add_argument(
        "--merge",
        type=Path,
        nargs="+",
        default=None,
        metavar="CSV",
        help="run nothing: join the rows of earlier runs' CSV files (say, one a p, run one after"
        " the other) into one table, CSV and heatmap",
    )
    args = parser.parse_args()
    figures = ROOT / "benchmarks" / "figures"
    out_csv = args.csv or figures / f"regime_criteria2d_{args.map}.csv"
    out_png = args.plot or figures / f"regime_criteria2d_{args.map}.png"
    if args.merge:
        if out_csv.resolve() in {path.resolve() for path in args.merge}:
            print(f"--csv {out_csv} is one of the files to merge; name another", file=sys.stderr)
            return 2
        merged = [row for path in args.merge for row in read_rows(path)]
        show(merged)
        write_rows(out_csv, merged)
        plot(merged, out_png, args.map)
        print(
            f"\nmerged {len(merged)} rows of {len(args.merge)} files into {out_csv} and {out_png}"
        )
        return 0
    optima = {p: recorded_optimum(args.map, p) for p in args.p}
    missing = [p for p, best in optima.items() if best is None]
    if missing:
        print(f"no recorded optimum for {args.map} at p {missing}", file=sys.stderr)
        return 2
    print(f"machine: {machine()}")
    print(f"{args.map}: N = {args.samples} worlds per tau and p (seeds 0..N-1), tau {args.tau}")
    began, cpu = time.perf_counter(), time.process_time()
    rows: list[dict[str, float]] = []
    with ProcessPoolExecutor(args.workers) as pool:
        for tau in args.tau:
            for p in args.p:
                tasks = [(str(MAPS[args.map]), p, seed, tau) for seed in range(args.samples)]
                data = np.asarray(list(pool.map(one_world, tasks)), dtype=np.float64)
                best = optima[p]
                assert best is not None
                rows.append(rows_of(tau, p, best, data))
                print(f"  tau {tau:g} p {p:g}: done", flush=True)
    show(rows)
    write_rows(out_csv, rows)
    plot(rows, out_png, args.map)
    print(f"\nwrote {out_csv} and {out_png}")
    print_cost(began, cpu)
    return 0


if __name__ == "__main__":
    sys.exit(main())
