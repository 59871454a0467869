"""The paper's Fig. 11: time-distance charts of the parallel method, with the FSS of each cycle.

Usage: ``.venv/bin/python benchmarks/fig11.py [--out benchmarks/figures] [--tau-fast 0.005]``

For ``scenarios/p010.yaml``, ``p025.yaml``, ``p040.yaml`` and ``p080.yaml`` (initial
p_passable 0.1, 0.25, 0.4, 0.8; seed 0, so the width is sampled from the prior with seed 0) one
mission of the ``parallel`` strategy runs on the virtual clock, traced. The chart has time
upwards and the robot's position to the right, one panel per p: the robot's path (blue), the
``sequential`` strategy's path on the same world (grey, dashed), each cycle's end (a tick on the
path), the FSS that cycle reported as a grey strip spanning its points over the time the robot
acted on it (until the next report or the commit), the committed observation point (a red
triangle at the commit instant) and each observation (a star, with its classification).

Row 1 runs the scenario files as they are (tau = 0.05 s per evaluation, so cycle 0 costs
8 x 21 x 0.05 = 8.4 s); row 2 runs the same worlds with a ten times faster planner
(``--tau-fast``, default 0.005), where the planner gets through more cycles before committing.

Printed: for each run, every cycle's report as the executive read it (time, robot position,
FSS, p*, FP*'s first point, C_FP*, min C_new, C_exp, D_all, D_to_min, penalty and the decision)
as Markdown tables, and the checks of the paper's statements (section 6 of the model page):

1. the FSS of cycle 0 lies nearer x* as p_passable grows (its mean rises with p);
2. the first action is faster as p_passable grows (the instant of the first motion falls);
3. at p_passable 0.8 the FSS is empty at once and the initial incumbent is executed
   immediately (the cycle-0 report is "settled" and the plan executed is the root's feasible
   plan, observing at x*).

Writes ``fig11.png`` (dpi 110) and ``fig11.csv`` (every cycle of every run) to ``--out``.
Exits 1 when a statement of the paper is not reproduced with the scenario files (row 1);
row 2 is reported, not checked.
"""

from __future__ import annotations

import argparse
import csv
import itertools
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from _common import save_png

from pacexec import MemorySink, MissionResult, Scenario, Trace, load_scenario, run_mission_sync

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ("p010", "p025", "p040", "p080")


@dataclass(frozen=True)
class Run:
    name: str
    label: str
    scenario: Scenario
    parallel: MissionResult
    sequential: MissionResult
    events: list[dict[str, Any]]

    @property
    def p(self) -> float:
        p = self.scenario.world.p_passable
        assert p is not None
        return p

    def cycles(self) -> list[dict[str, Any]]:
        return [e for e in self.events if e["event"] == "cycle"]

    def commits(self) -> list[dict[str, Any]]:
        return [e for e in self.events if e["event"] == "commit"]

    def first_motion(self) -> float:
        return float(next(e["t"] for e in self.events if e["event"] == "retarget"))


def run(name: str, label: str, tau: float | None) -> Run:
    scenario = load_scenario(ROOT / "scenarios" / f"{name}.yaml")
    if tau is not None:
        scenario = scenario.with_overrides(planner={**scenario.planner.model_dump(), "tau": tau})
    sink = MemorySink()
    parallel = run_mission_sync(scenario, strategy="parallel", clock="virtual", trace=Trace(sink))
    sequential = run_mission_sync(scenario, strategy="sequential", clock="virtual")
    return Run(name, label, scenario, parallel, sequential, sink.events)


def _num(value: Any, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return f"{value:.{digits}f}"


def _fss(points: list[float]) -> str:
    if not points:
        return "∅"
    if len(points) <= 3:
        return "{" + ", ".join(f"{x:g}" for x in points) + "}"
    return f"{points[0]:g}..{points[-1]:g} ({len(points)})"


def table(r: Run) -> str:
    world = r.scenario.world
    lines = [
        f"**{r.label}, p_passable {r.p:g}** (true width {r.parallel.true_width:.3f} m, "
        f"{'passable' if (r.parallel.true_width or 0) > world.robot_width else 'impassable'}): "
        f"parallel {r.parallel.mission_time:.2f} s, sequential {r.sequential.mission_time:.2f} s",
        "",
        "| ep | cycle | t [s] | x [m] | FSS [m] | p* | FP* first | C_FP* | min C_new | C_exp | "
        "D_all | D_to_min | penalty | decision |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for e in r.cycles():
        decision = e["case"] + (" → commit" if e["commit"] else f" → head for {e['target']:g}")
        if not e["commit"] and e["target"] is None:
            decision = e["case"] + " → stand"
        lines.append(
            f"| {e['episode']} | {e['cycle']} | {e['t']:.2f} | {e['x']:.2f} | {_fss(e['fss'])} | "
            f"{_num(e['p_star'], 1)} | {e['fp_star_first']:g} | {_num(e['c_fp_star'])} | "
            f"{_num(e['min_c_new'])} | {e['c_exp']:.2f} | {e['d_all']:.2f} | "
            f"{e['d_to_min']:.2f} | {e['penalty']:.2f} | {decision} |"
        )
    observed = ", ".join(
        f"{o.position:g} m at {o.time:.1f} s → {o.classification}" for o in r.parallel.observations
    )
    lines += ["", f"Observations: {observed}; route {r.parallel.route}."]
    return "\n".join(lines)


def draw(runs: list[list[Run]], path: Path) -> None:
    import matplotlib.figure

    rows, cols = len(runs), len(runs[0])
    fig = matplotlib.figure.Figure(figsize=(3.3 * cols, 3.9 * rows), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False)
    for row, row_runs in enumerate(runs):
        for col, r in enumerate(row_runs):
            _panel(axes[row][col], r)
            if col == 0:
                axes[row][col].set_ylabel(f"{r.label}\ntime [s]")
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = [
        Line2D([], [], color="tab:blue", lw=1.6, label="robot (parallel)"),
        Line2D([], [], color="0.45", lw=1.0, ls="--", label="robot (sequential)"),
        Line2D([], [], color="k", marker="_", ls="", ms=9, mew=1.4, label="end of a cycle"),
        Patch(color="0.55", alpha=0.35, label="FSS acted on until the next cycle"),
        Line2D([], [], color="tab:red", marker="v", ls="", label="committed observation point"),
        Line2D([], [], color="tab:red", marker="*", ls="", ms=9, label="observation"),
    ]
    fig.legend(handles=handles, loc="outside lower center", ncols=6, fontsize=8, frameon=False)
    save_png(fig, path)


def _panel(ax: Any, r: Run) -> None:
    world = r.scenario.world
    for x in (world.x0, world.x_star, world.x_gate):
        ax.axvline(x, color="0.8", lw=0.7, ls="--")
    cycles = r.cycles()
    end = r.parallel.mission_time
    # Each FSS spans the time the robot acted on it: until the next report or the commit.
    for i, e in enumerate(cycles):
        t0 = e["t"]
        t1 = t0 + 0.006 * end  # a commit: the FSS is no longer acted on
        if not e["commit"] and i + 1 < len(cycles):
            t1 = cycles[i + 1]["t"]
        if e["fss"]:
            lo, hi = min(e["fss"]), max(e["fss"])
            ax.fill_between([lo - 0.12, hi + 0.12], t0, t1, color="0.55", alpha=0.35, lw=0)
    seq = r.sequential.path
    ax.plot([x for _, x in seq], [t for t, _ in seq], color="0.45", lw=1.0, ls="--")
    path = r.parallel.path
    ax.plot([x for _, x in path], [t for t, _ in path], color="tab:blue", lw=1.6)
    ax.plot([e["x"] for e in cycles], [e["t"] for e in cycles], "_", color="k", ms=9, mew=1.4)
    for c in r.commits():
        ax.plot(c["observe_at"], c["t"], "v", color="tab:red", ms=6)
    for obs in r.parallel.observations:
        ax.plot(obs.position, obs.time, "*", color="tab:red", ms=9)
        ax.annotate(
            obs.classification[:3],
            (obs.position, obs.time),
            fontsize=7,
            xytext=(4, -3),
            textcoords="offset points",
        )
    ax.set_xlim(world.x0 - 0.3, world.x_gate + 0.5)
    top = max(e["t"] for e in cycles)
    last_obs = max(o.time for o in r.parallel.observations)
    ax.set_ylim(0.0, max(top, last_obs) * 1.12 + 1.0)
    ax.set_xlabel("position [m]")
    ax.set_title(
        f"p_passable {r.p:g}: parallel {r.parallel.mission_time:.1f} s, "
        f"sequential {r.sequential.mission_time:.1f} s",
        fontsize=8,
    )
    ax.grid(alpha=0.2)


def write_csv(runs: list[Run], path: Path) -> None:
    fields = [
        "episode", "cycle", "t", "x", "fss", "p_star", "fp_star_first", "c_fp_star",
        "min_c_new", "c_exp", "d_all", "d_to_min", "penalty", "case", "commit", "target",
    ]  # fmt: skip
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(["run", "p_passable", "tau", *fields])
        for r in runs:
            for e in r.cycles():
                values = [
                    " ".join(f"{x:g}" for x in e["fss"]) if k == "fss" else e[k] for k in fields
                ]
                writer.writerow([r.label, r.p, r.scenario.planner.tau, *values])


def checks(row: list[Run]) -> list[tuple[str, bool, str]]:
    """The paper's three statements, checked on one row of runs (ascending p)."""
    by_p = sorted(row, key=lambda r: r.p)
    means = [sum(r.cycles()[0]["fss"]) / max(len(r.cycles()[0]["fss"]), 1) for r in by_p]
    nearer = all(a < b for a, b in itertools.pairwise(means))
    motions = [r.first_motion() for r in by_p]
    commits = [r.commits()[0]["t"] for r in by_p]
    looks = [r.parallel.observations[0].time for r in by_p]
    faster = all(a > b for a, b in itertools.pairwise(motions))
    high = next(r for r in by_p if abs(r.p - 0.8) < 1e-9)
    first = high.cycles()[0]
    commit = high.commits()[0]
    at_once = (
        first["commit"]
        and first["case"] == "commit-at-once"
        and commit["observe_at"] == high.scenario.world.x_star
    )
    ps = ", ".join(f"{r.p:g}" for r in by_p)
    return [
        (
            "FSS nearer x* as p grows",
            nearer,
            f"mean of the cycle-0 FSS at p = {ps}: " + ", ".join(f"{m:.2f}" for m in means),
        ),
        (
            "first action faster as p grows",
            faster,
            f"at p = {ps}: first motion at "
            + ", ".join(f"{t:.2f}" for t in motions)
            + " s; first commit at "
            + ", ".join(f"{t:.2f}" for t in commits)
            + " s; first observation at "
            + ", ".join(f"{t:.2f}" for t in looks)
            + " s",
        ),
        (
            "p 0.8: FSS empty at once, initial incumbent executed",
            bool(at_once),
            f"cycle 0: FSS {_fss(first['fss'])}, FP* first {first['fp_star_first']:g}, "
            f"C_FP* {first['c_fp_star']:.3f}, min C_new {_num(first['min_c_new'])}, case "
            f"{first['case']}; committed at cycle {commit['cycle']} ({commit['t']:.2f} s) to "
            f"observe at {commit['observe_at']:g} m",
        ),
    ]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "figures")
    parser.add_argument("--tau-fast", type=float, default=0.005, help="tau of the second row")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    rows = [
        [run(name, "scenario files (tau 0.05)", None) for name in SCENARIOS],
        [run(name, f"faster planner (tau {args.tau_fast:g})", args.tau_fast) for name in SCENARIOS],
    ]
    print(
        "Fig. 11: one parallel mission per scenario on the virtual clock (seed 0; the sequential"
        " strategy on the same world for comparison). Costs count from the episode's origin.\n"
    )
    for row in rows:
        for r in row:
            print(table(r) + "\n")
    failures = 0
    for i, row in enumerate(rows):
        print(f"Checks of the paper's statements, {row[0].label}{'' if i == 0 else ' (reported)'}:")
        for what, ok, detail in checks(row):
            print(f"- {what}: {'reproduced' if ok else 'NOT reproduced'} ({detail})")
            failures += int(not ok and i == 0)
        print()
    draw(rows, args.out / "fig11.png")
    write_csv([r for row in rows for r in row], args.out / "fig11.csv")
    print(f"wrote {args.out / 'fig11.png'} and {args.out / 'fig11.csv'}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
