"""Where looking pays: the hallway at once against the optimum with and without the action.

Usage: ``.venv/bin/python benchmarks/where_looking_pays.py [--quick] [--p 0.05 0.1 ...]
[--plot benchmarks/figures/where_looking_pays.png]``

docs/model.md section 10 lets the robot take the hallway from where it stands without looking
(``World.detour_now``). For each world below and each prior p_passable this prints, from the
optimal reference (:func:`~pacexec._planning.optimal.optimal_plan`, default resolution, the
planner's default 21-point grid, robot at x0 with the prior, zero planning time):

- **hallway** detour(x0): the hallway at once, no look;
- **forced look**: the optimum with ``detour_now=False`` (every plan observes first and only
  detours on an "impassable" classification: the paper's reference);
- **with the action**: the optimum with ``detour_now=True`` (the hallway at the root and after
  every unknown outcome), and its first action (``hallway`` or the first look [m]);
- **forced / with**: what the action saves, as a ratio;
- **looking pays**: the optimum with the action lies more than ``--margin`` (0.5 %) below the
  hallway at once.

Worlds: the default; a longer hallway (l_detour 60); a sharper camera (vision_a 0.0025); a
shorter trip to the gate (x0 = 4, the hallway still 30 m from x0); and candidates for a default
world where looking pays across the middle of the p range. Writes one panel per world (cost
against p, the three curves) to ``--plot``. Each world and p takes two solves (about 0.3 s
each on an idle core).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from _common import machine, save_png

from pacexec import World
from pacexec._planning.optimal import OptimalResult, optimal_plan

ROOT = Path(__file__).resolve().parent.parent
PS = (0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95)
QUICK_PS = (0.1, 0.3, 0.5, 0.7, 0.9)

#: (label, world fields other than p_passable): the model page's world, the shipped default
#: scenario's, the three others the question asks for, then other candidate defaults.
WORLDS: tuple[tuple[str, dict[str, float]], ...] = (
    ("the model page's world", {}),
    ("scenarios/default.yaml (x0 = 5)", {"x0": 5.0}),
    ("longer hallway (l_detour 60)", {"l_detour": 60.0}),
    ("sharper camera (vision_a 0.0025)", {"vision_a": 0.0025}),
    ("shorter trip to the gate (x0 = 4)", {"x0": 4.0}),
    ("candidate: x0 = 6", {"x0": 6.0}),
    ("candidate: x0 = 4, vision_a 0.0025", {"x0": 4.0, "vision_a": 0.0025}),
)
QUICK_WORLDS = WORLDS[:5]


def solve(fields: dict[str, float], p: float) -> OptimalResult:
    """The optimal reference of the world with ``fields`` at ``p``, the hallway allowed (it
    also solves the forced look: ``forced_look_cost``)."""
    world = World.model_validate({**fields, "p_passable": p, "detour_now": True})
    return optimal_plan(world, estimate_error=False)


def pays(result: OptimalResult, margin: float) -> bool:
    """Whether the optimum with the action is below the hallway at once by more than
    ``margin`` (relative): looking is worth its drive there and back."""
    return result.optimal_cost < result.hallway_cost * (1.0 - margin)


def table(label: str, results: dict[float, OptimalResult], margin: float) -> None:
    print(f"### {label}\n")
    print(
        "| p | hallway at once [s] | forced look [s] | with the action [s] | first action "
        "| forced / with | looking pays |"
    )
    print("|---|---|---|---|---|---|---|")
    for p, r in results.items():
        first = "hallway" if r.hallway_first else f"look at {r.first_observation:g} m"
        assert r.forced_look_cost is not None  # solve() asks for it
        print(
            f"| {p:g} | {r.hallway_cost:.3f} | {r.forced_look_cost:.3f} | {r.optimal_cost:.3f} "
            f"| {first} | {r.forced_look_cost / r.optimal_cost:.4f} "
            f"| {'yes' if pays(r, margin) else 'no'} |"
        )
    paying = [p for p, r in results.items() if pays(r, margin)]
    span = f"{min(paying):g}-{max(paying):g}" if paying else "none"
    gaps = [p for p in results if min(paying or [2.0]) < p < max(paying or [-1.0])]
    holes = [p for p in gaps if p not in paying]
    note = f" (except {', '.join(f'{p:g}' for p in holes)})" if holes else ""
    print(f"\nLooking pays (more than {margin:.1%} below the hallway) at p {span}{note}.\n")


def plot(all_results: dict[str, dict[float, OptimalResult]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.figure

    n = len(all_results)
    columns = min(n, 4)
    rows = -(-n // columns)
    fig = matplotlib.figure.Figure(figsize=(3.6 * columns, 3.1 * rows), layout="constrained")
    axes = fig.subplots(rows, columns, squeeze=False).ravel()
    for ax, (label, results) in zip(axes, all_results.items(), strict=False):
        ps = list(results)
        ax.plot(ps, [r.hallway_cost for r in results.values()], "k--", label="hallway at once")
        ax.plot(ps, [r.forced_look_cost for r in results.values()], "o-", ms=3, label="forced look")
        ax.plot(ps, [r.optimal_cost for r in results.values()], "s-", ms=3, label="with the action")
        ax.set_title(label, fontsize=8)
        ax.set_xlabel("prior p_passable", fontsize=8)
        ax.set_ylabel("expected cost [s]", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    for ax in axes[n:]:
        ax.set_visible(False)
    axes[0].legend(fontsize=7)
    save_png(fig, path)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="5 values of p, the first 5 worlds")
    parser.add_argument("--p", type=float, nargs="+", default=None, help="the p grid")
    parser.add_argument("--margin", type=float, default=0.005, help="'looking pays' threshold")
    parser.add_argument(
        "--plot", default=str(ROOT / "benchmarks" / "figures" / "where_looking_pays.png")
    )
    args = parser.parse_args(argv)
    ps = tuple(args.p) if args.p else (QUICK_PS if args.quick else PS)
    worlds = QUICK_WORLDS if args.quick else WORLDS
    print(
        f"where looking pays: {machine()}; optimal_plan(world, estimate_error=False), default "
        f"Resolution and 21-point grid, from x0 with the prior; p = {', '.join(map(str, ps))}\n"
    )
    began = time.perf_counter()
    all_results: dict[str, dict[float, OptimalResult]] = {}
    for label, fields in worlds:
        all_results[label] = {p: solve(fields, p) for p in ps}
        table(label, all_results[label], args.margin)
    print(f"{len(worlds) * len(ps) * 2} solves in {time.perf_counter() - began:.0f} s wall clock")
    plot(all_results, Path(args.plot))
    print(f"figure: {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
