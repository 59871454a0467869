"""Consistency criteria on the 2-D maps, paired: strict, bounded regret, expected gain, clusters,
stand (issue 19).

Run it as ``python benchmarks/criteria2d.py`` (``--help`` for the options). For each map and p
it samples N worlds (seeds 0..N-1: the same true widths and measurement noise for every
strategy, as ``regret2d.py`` and a sweep pair them) and runs ``sequential`` and five
strategies that are ``hiding`` (both of its levers: the sliced first cycle and planning while
acting) with another consistency criterion:

- ``strict``: ``hiding`` with the paper's strict criterion (docs/model.md section 11;
  ``hiding``'s own was strict until this round);
- ``regret-0.5``: ``Strategy.regret`` = 0.5 m (one lattice spacing);
- ``expected-gain``: :class:`pacexec.ExpectedGain` (its defaults): ``hiding`` as shipped;
- ``clusters``: :class:`pacexec.Clusters` (its defaults: link 1 m, regret 0.5 m,
  hysteresis 0.5);
- ``stand``: :class:`pacexec.Stand`, no motion while planning.

It prints, per map, p and strategy: the mean mission time with its 95 % half-width (t), its
ratio to the 2-D optimum (the stratified mean by the gate's truth, as a sweep's, over
:func:`pacexec.optimal_plan2d` under the scenario's ``detour_now``), the mean idle time, the
paired saving over ``sequential`` and over ``strict`` with their 95 % half-widths (t, n - 1
degrees of freedom), and the two measures of dithering of ``MissionResult``: heading reversals
a mission and the search path over the shortest path to the last look. It writes the table as
a CSV and draws it (``--csv``, ``--plot``). Every parameter was chosen before the run.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import math
import sys
import time
from concurrent.futures import Future, ProcessPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np
from _common import half_width, machine, print_cost, save_png, write_rows

from pacexec import Clusters, ExpectedGain, Stand, run
from pacexec._edges.mission import Mission
from pacexec._edges.optimal_summary import scenario_optimal_cost
from pacexec._edges.scenario import load_scenario
from pacexec._edges.sweep.confidence import MeanCI
from pacexec._executive import STRATEGIES, Strategy, with_consistency

ROOT = Path(__file__).resolve().parents[1]
MAPS = {
    "office": ROOT / "benchmarks/scenarios/office_look.yaml",
    "corner": ROOT / "benchmarks/scenarios/corner_look.yaml",
    # not a map: the corridor of scenarios/default.yaml (the hallway allowed), for the same
    # criteria on a line (--maps corridor)
    "corridor": ROOT / "scenarios/default.yaml",
}
NAMES = ["sequential", "strict", "regret-0.5", "expected-gain", "clusters", "stand"]
STRICT = NAMES.index("strict")
FIELDS = ["mission", "idle", "reversals", "search", "shortest", "passable"]


def strategies() -> list[Strategy]:
    """The strategies compared, in :data:`NAMES`' order (fresh criteria: they keep state),
    then strict and expected gain with fewer of `hiding`'s levers (``levers2d.py``): whole
    cycles as the paper's `parallel` (``/whole``), and the sliced first cycle alone, nothing
    prepared while acting (``/sliced``: the built-in `sliced`)."""
    hiding, sliced = (with_consistency(STRATEGIES[n], "strict") for n in ("hiding", "sliced"))
    parallel = STRATEGIES["parallel"]
    return [
        STRATEGIES["sequential"],
        dataclasses.replace(hiding, name="strict"),
        dataclasses.replace(hiding, name="regret-0.5", regret=0.5),
        dataclasses.replace(hiding, name="expected-gain", consistency=ExpectedGain()),
        dataclasses.replace(hiding, name="clusters", consistency=Clusters()),
        dataclasses.replace(hiding, name="stand", consistency=Stand()),
        dataclasses.replace(parallel, name="strict/whole"),
        dataclasses.replace(sliced, name="strict/sliced"),
        dataclasses.replace(parallel, name="expected-gain/whole", consistency=ExpectedGain()),
        dataclasses.replace(sliced, name="expected-gain/sliced", consistency=ExpectedGain()),
    ]


def one_world(args: tuple[str, float, int]) -> list[tuple[float, ...]]:
    path, p, seed = args
    return run_world(path, p, seed, NAMES)


def run_world(
    path: str, p: float, seed: int, names: list[str], tau: float | None = None
) -> list[tuple[float, ...]]:
    """The :data:`FIELDS` of each strategy of ``names`` (of :func:`strategies`), in that
    order, in one world, with the planner's tau set to ``tau`` (None: the scenario's)."""
    scenario = load_scenario(path).with_p_passable(p)
    if tau is not None:
        scenario = scenario.with_overrides(planner={**scenario.planner.model_dump(), "tau": tau})
    out: list[tuple[float, ...]] = []
    by_name = {strategy.name: strategy for strategy in strategies()}
    for name in names:
        strategy = by_name[name]
        r = run(Mission(scenario, strategy=strategy, seed=seed).run())
        passable = r.true_width is not None and r.true_width > scenario.robot_width
        out.append(
            (r.mission_time, r.idle_time, r.heading_reversals, r.search_path, r.search_shortest,
             float(passable))
        )  # fmt: skip
    return out


def optimum(args: tuple[str, float]) -> float:
    path, p = args
    return scenario_optimal_cost(load_scenario(path).with_p_passable(p))


def recorded_optimum(name: str, p: float) -> float | None:
    """The optimum the sweep of ``name``'s map recorded at ``p`` (RESULTS.md, "Every strategy
    on the office map" and "round the corner": the same :func:`scenario_optimal_cost`), or
    None when it has no row for ``p``."""
    path = ROOT / f"benchmarks/figures/map2d_{name}_look.csv"
    if not path.exists():
        return None
    with path.open(encoding="utf-8") as rows:
        for row in csv.DictReader(rows):
            if math.isclose(float(row["p"]), p, abs_tol=1e-9):
                return float(row["optimal_cost"])
    return None


def rows_of(name: str, p: float, best: float, data: np.ndarray) -> list[dict[str, float | str]]:
    """The table's rows of one map and p; ``data`` is (N, strategies, FIELDS)."""
    rows: list[dict[str, float | str]] = []
    base = data[:, 0, 0]
    for k, strategy in enumerate(NAMES):
        times, idle, rev = data[:, k, 0], data[:, k, 1], data[:, k, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = data[:, k, 3] / data[:, k, 4]
        finite = ratio[np.isfinite(ratio)]
        saved = base - times
        # the sweeps' estimator: strata by the gate's truth, whose probability p is known
        strat = MeanCI.stratified(times.tolist(), (data[:, k, 5] > 0.5).tolist(), p)
        than_strict = data[:, STRICT, 0] - times  # paired by world, as the saving over seq.
        rows.append(
            {
                "map": name,
                "p": p,
                "strategy": strategy,
                "n": len(times),
                "optimum": best,
                "mission": float(times.mean()),
                "mission_hw": half_width(times),
                "ratio": strat.mean / best,
                "ratio_hw": strat.half_width / best,
                "idle": float(idle.mean()),
                "saved": float(saved.mean()) if k else 0.0,
                "saved_hw": half_width(saved) if k else 0.0,
                "vs_strict": float(than_strict.mean()) if k > STRICT else 0.0,
                "vs_strict_hw": half_width(than_strict) if k > STRICT else 0.0,
                "reversals": float(rev.mean()),
                "reversals_max": float(rev.max()),
                "search_ratio": float(finite.mean()) if len(finite) else math.nan,
                "search_excess": float(np.mean(data[:, k, 3] - data[:, k, 4])),
            }
        )
    return rows


def show(rows: list[dict[str, float | str]]) -> None:
    first = rows[0]
    print(f"\n{first['map']} p {first['p']:g}: optimum {first['optimum']:.2f} s, N = {first['n']}")
    print(
        f"  {'strategy':14s} {'mission [s]':>16s} {'/ optimum':>9s} {'idle [s]':>9s}"
        f" {'saved vs sequential [s]':>24s} {'saved vs strict [s]':>20s} {'reversals':>9s}"
        f" {'path/shortest':>13s}"
    )
    for row in rows:
        saved = f"{row['saved']:8.2f} +- {row['saved_hw']:5.2f}"
        if row["strategy"] == "sequential":
            saved = ""
        than_strict = f"{row['vs_strict']:7.2f} +- {row['vs_strict_hw']:5.2f}"
        if row["strategy"] in ("sequential", "strict"):
            than_strict = ""
        print(
            f"  {row['strategy']:14s} {row['mission']:8.2f} +- {row['mission_hw']:5.2f}"
            f" {row['ratio']:9.4f} {row['idle']:9.2f} {saved:>24s} {than_strict:>20s}"
            f" {row['reversals']:9.2f} {row['search_ratio']:13.4f}"
        )


def plot(rows: list[dict[str, float | str]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    maps = list(dict.fromkeys(str(r["map"]) for r in rows))
    panels = [
        ("ratio", "mission / 2-D optimum"),
        ("idle", "idle [s]"),
        ("reversals", "heading reversals a mission"),
    ]
    fig, axes = plt.subplots(len(maps), 3, figsize=(13, 3.6 * len(maps)), squeeze=False)
    for i, name in enumerate(maps):
        for j, (key, label) in enumerate(panels):
            ax = axes[i][j]
            for k, strategy in enumerate(NAMES):
                if key == "ratio" and strategy == "sequential":
                    continue
                style = {"color": f"C{k}", "marker": "o", "ms": 3, "label": strategy}
                mine = [r for r in rows if r["map"] == name and r["strategy"] == strategy]
                ps = [float(r["p"]) for r in mine]
                ys = [float(r[key]) for r in mine]
                if key == "ratio":
                    err = [float(r["ratio_hw"]) for r in mine]
                    ax.errorbar(ps, ys, yerr=err, capsize=2, **style)
                else:
                    ax.plot(ps, ys, **style)
            if key == "ratio":
                ax.axhline(1.05, color="grey", lw=0.8, ls="--")
                ax.axhline(1.03, color="grey", lw=0.8, ls=":")
            ax.set_title(f"{name}: {label}")
            ax.set_xlabel("p (prior probability the gate is passable)")
            ax.grid(alpha=0.3)
        axes[i][1].legend(fontsize=7)
    fig.tight_layout()
    save_png(fig, path)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--maps", nargs="+", default=["office", "corner"], choices=list(MAPS))
    parser.add_argument("--p", type=float, nargs="+", default=[0.1, 0.5, 0.9])
    parser.add_argument("--samples", type=int, default=40)
    parser.add_argument(
        "--compute-optima",
        action="store_true",
        help="solve the 2-D optimum at each p (20-40 s of CPU each) instead of reading it from "
        "the maps' sweep CSVs, benchmarks/figures/map2d_*_look.csv",
    )
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--csv", type=Path, default=ROOT / "benchmarks/figures/criteria2d.csv")
    parser.add_argument("--plot", type=Path, default=ROOT / "benchmarks/figures/criteria2d.png")
    parser.add_argument(
        "--replot", action="store_true", help="only draw --plot again from the table in --csv"
    )
    args = parser.parse_args()
    if args.replot:
        with args.csv.open(encoding="utf-8") as saved:
            drawn: list[dict[str, float | str]] = [
                {k: v if k in ("map", "strategy") else float(v) for k, v in row.items()}
                for row in csv.DictReader(saved)
            ]
        plot(drawn, args.plot)
        return 0
    print(f"machine: {machine()}")
    print(f"N = {args.samples} worlds per map and p (seeds 0..N-1), p {args.p}")
    began, cpu = time.perf_counter(), time.process_time()
    table: list[dict[str, float | str]] = []
    with ProcessPoolExecutor(args.workers) as pool:
        optima: dict[tuple[str, float], Future[float]] = {}
        for m in args.maps:
            for p in args.p:
                known = None if args.compute_optima else recorded_optimum(m, p)
                if known is None:
                    optima[(m, p)] = pool.submit(optimum, (str(MAPS[m]), p))
                else:
                    done: Future[float] = Future()
                    done.set_result(known)
                    optima[(m, p)] = done
        for name in args.maps:
            for p in args.p:
                tasks = [(str(MAPS[name]), p, seed) for seed in range(args.samples)]
                data = np.asarray(list(pool.map(one_world, tasks)), dtype=np.float64)
                rows = rows_of(name, p, optima[(name, p)].result(), data)
                show(rows)
                table += rows
    write_rows(args.csv, table)
    plot(table, args.plot)
    print(f"\nwrote {args.csv} and {args.plot}")
    print_cost(began, cpu)
    return 0


if __name__ == "__main__":
    sys.exit(main())
