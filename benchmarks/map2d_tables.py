"""How long building a 2-D map takes, above all its distance tables, for the shipped maps.

Run it as ``python benchmarks/map2d_tables.py`` (``--help`` for the options). For each map of
``scenarios/maps/`` it builds the :class:`~pacexec._model.map2d.Map2D` ``--repeat`` times and
prints the best real time of the whole build and of the distance tables alone (sight weights of
every key point to the graph's vertices, the two min-plus products, the direct sightings), with
the sizes that drive them: candidates, observations, key points K, graph vertices V.

``--plot DIR`` also draws each map to ``DIR/<map>.png`` (walls, obstacles, free space, gates
with entry and exit, candidates, the hallway and the route through each gate from the start),
to look at; the pictures are not part of the repository.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _common import machine, save_png

from pacexec._model.map2d import Map2D, load_map2d
from pacexec._model.map2d.build import distance_tables

MAPS = Path(__file__).resolve().parents[1] / "scenarios" / "maps"


def read_map(path: Path) -> dict[str, Any]:
    """The ``world2d:`` section of a map file."""
    document = yaml.safe_load(path.read_text(encoding="utf-8"))
    section: dict[str, Any] = document["world2d"]
    return section


def best_of(repeat: int, work: Any) -> float:
    """The least real time [s] of ``repeat`` calls of ``work()``."""
    times = []
    for _ in range(repeat):
        began = time.perf_counter()
        work()
        times.append(time.perf_counter() - began)
    return min(times)


def draw(world: Map2D, path: Path, title: str) -> Path:
    """Draw the map to a PNG at ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import shapely

    fig, ax = plt.subplots(figsize=(8, 6))
    ax.set_aspect("equal")
    ax.set_title(title)
    ax.fill(*world.boundary.exterior.xy, color="white", edgecolor="black", linewidth=2)
    for part in shapely.get_parts(world.free_space):
        ax.fill(*part.exterior.xy, color="#e6f0ff", linewidth=0)
        for hole in part.interiors:
            ax.fill(*hole.xy, color="white", linewidth=0)
    for obstacle in world.obstacles:
        ax.fill(*obstacle.exterior.xy, color="#8b6d4b", edgecolor="black", linewidth=0.5)
    candidates = world.candidates
    ax.scatter(candidates[:, 0], candidates[:, 1], s=6, color="#2a7", label="candidates")
    hallway = world.route(world.start, ())
    ax.plot(*hallway.polyline.T, color="#c33", linewidth=1.5, label="hallway (gates closed)")
    for gate in world.gates:
        ax.plot(*gate.jambs.T, color="orange", linewidth=4, solid_capstyle="butt")
        ax.annotate(
            gate.name,
            (gate.midpoint[0], gate.midpoint[1]),
            xytext=(6, 6),
            textcoords="offset points",
        )
        ax.scatter(gate.entry[0], gate.entry[1], marker=">", color="blue", s=30, zorder=3)
        ax.scatter(gate.exit[0], gate.exit[1], marker="s", color="purple", s=20, zorder=3)
        through = world.pass_route(world.start, gate.index)
        ax.plot(*through.polyline.T, color="#33c", linewidth=1, linestyle="--")
    ax.plot([], [], color="#33c", linestyle="--", label="through each gate")
    ax.scatter(
        world.start[0], world.start[1], marker="o", color="black", s=40, zorder=4, label="start"
    )
    ax.scatter(
        world.goal[0], world.goal[1], marker="*", color="black", s=80, zorder=4, label="goal"
    )
    ax.legend(loc="best", fontsize=7)
    fig.tight_layout()
    out = save_png(fig, path)
    plt.close(fig)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="builds per map (best is shown)")
    parser.add_argument("--spacing", type=float, default=0.5, help="lattice spacing [m]")
    parser.add_argument("--plot", type=Path, default=None, help="draw each map into this dir")
    parser.add_argument("maps", nargs="*", type=Path, help="map files (default: scenarios/maps)")
    args = parser.parse_args(argv)
    paths = args.maps or sorted(MAPS.glob("*.yaml"))
    print(f"{machine()}; lattice spacing {args.spacing:g} m")
    header = f"{'map':<12} {'build [s]':>9} {'tables [s]':>10} {'cand':>5} {'obs':>5} {'K':>5}"
    print(f"{header} {'V':>5}")
    for path in paths:
        data = read_map(path)
        world = load_map2d(data, spacing=args.spacing)
        build = best_of(args.repeat, lambda data=data: load_map2d(data, spacing=args.spacing))
        tables = best_of(
            args.repeat, lambda world=world: distance_tables(world.graph, world.points)
        )
        print(
            f"{path.stem:<12} {build:>9.3f} {tables:>10.3f} {world.n_candidates:>5} "
            f"{len(world.observations):>5} {len(world.points):>5} {len(world.graph.vertices):>5}"
        )
        if args.plot is not None:
            args.plot.mkdir(parents=True, exist_ok=True)
            print("  drew", draw(world, args.plot / f"{path.stem}.png", path.stem))
        assert np.isfinite(world.table[world.start_index, world.goal_index])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
