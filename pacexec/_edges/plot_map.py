"""The missions of a 2-D map drawn on the map (``--plot`` of a ``world2d:`` scenario).

One panel a mission, at most three a row: the walls and the obstacles, the gate (its gap, and
its entry, where a look is exact), the candidate observation points, the start and the goal,
and the robot's path; stars mark its looks, a diamond the end of the mission. Time is the
path's colour (early dark, late light), so that a robot that goes back and forth shows it.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._executive import MissionResult
from .._model.map2d import MapWorld
from .outputs import save_figure
from .plot import require_matplotlib

__all__ = ["map_figure", "plot_map_missions"]

XY = tuple[float, float]


def plot_map_missions(
    results: Sequence[MissionResult[XY]],
    world: MapWorld,
    path: str | Path,
    *,
    title: str | None = None,
) -> Path:
    """Draw each mission on the map (module docstring); returns the path written."""
    return save_figure(map_figure(results, world, title=title), path)


def map_figure(
    results: Sequence[MissionResult[XY]], world: MapWorld, *, title: str | None = None
) -> Any:
    """The figure of :func:`plot_map_missions`, not saved."""
    matplotlib = require_matplotlib()
    from matplotlib.lines import Line2D  # noqa: PLC0415 (the legend's handles)

    columns = min(3, max(1, len(results)))
    rows = math.ceil(max(1, len(results)) / columns)
    figure = matplotlib.figure.Figure(figsize=(5.2 * columns, 4.2 * rows + 0.6))
    axes = figure.subplots(rows, columns, squeeze=False)
    for ax in axes.ravel()[len(results) :]:
        ax.set_visible(False)
    for ax, result in zip(axes.ravel(), results, strict=False):
        _draw_map(ax, world)
        _draw_path(ax, result, world)
        ax.set_title(
            f"{result.strategy}: {result.mission_time:.1f} s, {result.route or '-'}", fontsize=9
        )
    handles = [
        Line2D([], [], marker="s", ls="", color="tab:blue", label="start"),
        Line2D([], [], marker="*", ls="", color="tab:green", markersize=10, label="goal"),
        Line2D([], [], color="tab:red", lw=2.5, label="gate"),
        Line2D([], [], marker="o", ls="", color="tab:red", label="its entry (exact look)"),
        Line2D([], [], marker=".", ls="", color="0.6", label="candidate points"),
        Line2D([], [], color=(0.1, 0.5, 0.9), lw=1.6, label="path (darker: earlier)"),
        Line2D(
            [], [], marker="*", ls="", color="tab:orange", markeredgecolor="k",
            markersize=11, label="look",
        ),
        Line2D([], [], marker="D", ls="", color="tab:purple", label="end"),
    ]  # fmt: skip
    figure.legend(handles=handles, loc="lower center", ncol=4, fontsize=8, frameon=False)
    figure.subplots_adjust(bottom=0.08 + 0.12 / rows, top=0.9 if title else 0.95)
    if title:
        figure.suptitle(title)
    return figure


def _draw_map(ax: Any, world: MapWorld) -> None:
    built = world.map2d
    x, y = built.boundary.exterior.xy
    ax.fill(x, y, facecolor="white", edgecolor="black", linewidth=1.2)
    for obstacle in built.obstacles:
        ox, oy = obstacle.exterior.xy
        ax.fill(ox, oy, facecolor="0.75", edgecolor="0.4", linewidth=0.6)
    candidates = np.asarray(built.candidates)
    ax.plot(candidates[:, 0], candidates[:, 1], ".", color="0.6", markersize=2)
    gate = built.gates[world.gate]
    ax.plot(gate.jambs[:, 0], gate.jambs[:, 1], "-", color="tab:red", linewidth=2.5)
    ax.plot(*gate.entry, "o", color="tab:red", markersize=4)
    ax.plot(*built.start, "s", color="tab:blue", markersize=6)
    ax.plot(*built.goal, "*", color="tab:green", markersize=10)
    ax.set_aspect("equal")
    ax.tick_params(labelsize=7)


def _draw_path(ax: Any, result: MissionResult[XY], world: MapWorld) -> None:
    """Each leg of the path along the world's shortest path (the gate's route for the last
    leg of a mission through the gate), shaded by time."""
    if not result.path:
        return
    legs = list(itertools.pairwise(result.path))
    span = max(result.path[-1][0] - result.path[0][0], 1e-9)
    for i, ((t, a), (_, b)) in enumerate(legs):
        last = i == len(legs) - 1
        target = world.destination("gate") if last and result.route == "gate" else b
        line = np.asarray(world.path(a, target) if a != b else [a, b], dtype=np.float64)
        level = (t - result.path[0][0]) / span
        ax.plot(line[:, 0], line[:, 1], "-", color=(0.1, 0.2 + 0.6 * level, 0.9), lw=1.6)
    for look in result.observations:
        ax.plot(*look.position, "*", color="tab:orange", markersize=11, markeredgecolor="k")
    ax.plot(*result.path[-1][1], "D", color="tab:purple", markersize=5)
