"""The missions of a 2-D map drawn on the map (``--plot`` of a ``world2d:`` scenario).

One panel a mission, at most three a row: the walls and the obstacles; the gate (its gap shaded
by the prior's P(passable), red closed to green open, and its entry, where a look is exact);
the candidate observation points, coloured by their C_new at the end of cycle 0 when given
(:func:`cycle_zero_c_new`; C_temp outside the FSS); the start and the goal; the robot's path,
shaded by time (early dark, late light, so that a robot that goes back and forth shows it); the
FSS as it shrank (a ring round every candidate that was in a report's FSS, darker the longer it
stayed); stars at the looks, each with its outcome (P passable, I impassable, ? unknown); a
diamond at the end.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._clock import run
from .._executive import MissionResult, Observation
from .._model.belief import prob_passable
from .._model.map2d import MapWorld
from .map_state import legs
from .outputs import save_figure
from .plot import require_matplotlib
from .scenario import Scenario

__all__ = [
    "OUTCOME_MARK", "cycle_zero_c_new", "draw_looks", "draw_map", "map_figure",
    "plot_map_missions",
]  # fmt: skip

XY = tuple[float, float]
#: The letter beside a look's star: what it concluded (the paper's Fig. 4).
OUTCOME_MARK = {"passable": "P", "impassable": "I", "unknown": "?"}
#: P(passable) 0 (closed) to 1 (open).
GATE_COLOURS = "RdYlGn"
C_NEW_COLOURS = "viridis_r"


def plot_map_missions(
    results: Sequence[MissionResult[XY]],
    world: MapWorld,
    path: str | Path,
    *,
    title: str | None = None,
    c_new: Mapping[XY, float] | None = None,
) -> Path:
    """Draw each mission on the map (module docstring); returns the path written."""
    return save_figure(map_figure(results, world, title=title, c_new=c_new), path)


def cycle_zero_c_new(scenario: Scenario) -> dict[XY, float]:
    """C_new [s] of every candidate at the end of cycle 0 of the scenario's first episode
    (from the start, the prior; the scenario's planner and predictor, no time charged): what
    the candidates are coloured by. A candidate outside the FSS has no predicted improvement,
    so its C_new is its C_temp."""
    from .mission import anytime_planner  # noqa: PLC0415 (the planner is heavy)

    on_map = scenario.map_world
    if on_map is None:
        raise ValueError("cycle_zero_c_new: the scenario has no world2d: map")
    planner = anytime_planner(on_map, "none", scenario)

    async def first_cycle() -> dict[XY, float]:
        episode: Any = planner.episode(on_map.start_point(), on_map.prior)
        await episode.__anext__()
        try:
            return {
                s.x: s.c_new if math.isfinite(s.c_new) else s.c_temp for s in episode.candidates()
            }
        finally:
            await episode.aclose()

    return run(first_cycle())


def map_figure(
    results: Sequence[MissionResult[XY]],
    world: MapWorld,
    *,
    title: str | None = None,
    c_new: Mapping[XY, float] | None = None,
) -> Any:
    """The figure of :func:`plot_map_missions`, not saved."""
    matplotlib = require_matplotlib()
    columns = min(3, max(1, len(results)))
    rows = math.ceil(max(1, len(results)) / columns)
    legend_rows = 2 if columns > 1 else 3  # one panel: a narrower legend, a row more
    below = 0.35 + 0.2 * legend_rows  # inches: the legend under the panels
    height = 4.2 * rows + 0.5 + below
    figure = matplotlib.figure.Figure(figsize=(max(5.2 * columns, 7.0), height))
    axes = figure.subplots(rows, columns, squeeze=False)
    for ax in axes.ravel()[len(results) :]:
        ax.set_visible(False)
    p_prior = float(prob_passable(world, world.prior.mu, world.prior.sigma))
    shading = None
    for ax, result in zip(axes.ravel(), results, strict=False):
        shading = draw_map(ax, world, p_passable=p_prior, c_new=c_new)
        _draw_fss(ax, result)
        _draw_path(ax, result, world)
        draw_looks(ax, result.observations)
        ax.set_title(
            f"{result.strategy}: {result.mission_time:.1f} s, {result.route or '-'}", fontsize=9
        )
    handles = legend_handles(c_new is not None)
    figure.legend(handles=handles, loc="lower center", ncol=math.ceil(len(handles) / legend_rows),
                  fontsize=8, frameon=False)  # fmt: skip
    right = 0.88 if shading is not None else 0.97
    figure.subplots_adjust(bottom=below / height, top=1 - (0.6 if title else 0.3) / height,
                           right=right)  # fmt: skip
    if shading is not None:  # a bar of its own beside the panels
        bar = figure.colorbar(shading, cax=figure.add_axes((0.9, 0.3, 0.012, 0.5)))
        bar.set_label("C_new at the end of cycle 0 [s]", fontsize=8)
        bar.ax.tick_params(labelsize=7)
    if title:
        figure.suptitle(title)
    return figure


def legend_handles(coloured: bool, *, animated: bool = False) -> list[Any]:
    """The legend of the map chart, or of a frame of the map animation."""
    from matplotlib.lines import Line2D  # noqa: PLC0415

    if animated:
        moving = [
            Line2D([], [], marker="o", ls="", color="0.3", label="p*"),
            Line2D([], [], marker="x", ls="", color="tab:red", mew=2, label="heading for"),
            Line2D([], [], color=(0.1, 0.5, 0.9), lw=1.6, label="path driven"),
            Line2D([], [], marker="o", ls="", color="tab:blue", markeredgecolor="k",
                   label="robot"),
        ]  # fmt: skip
    else:
        moving = [
            Line2D([], [], color=(0.1, 0.5, 0.9), lw=1.6, label="path (darker: earlier)"),
            Line2D([], [], marker="D", ls="", color="tab:purple", label="end"),
        ]
    return [
        Line2D([], [], marker="s", ls="", color="tab:blue", label="start"),
        Line2D([], [], marker="*", ls="", color="tab:green", markersize=10, label="goal"),
        Line2D([], [], color="gold", lw=3, label="gate (red closed .. green open)"),
        Line2D([], [], marker="o", ls="", color="tab:red", label="its entry (exact look)"),
        Line2D([], [], marker=".", ls="", color="0.6" if not coloured else "tab:cyan",
               label="candidates" + (" (colour: C_new)" if coloured else "")),
        Line2D([], [], marker="o", ls="", mfc="none", color="0.3", label="in the FSS"),
        Line2D([], [], marker="*", ls="", color="tab:orange", markeredgecolor="k",
               markersize=11, label="look (P / I / ?: outcome)"),
        *moving,
    ]  # fmt: skip


def draw_map(
    ax: Any, world: MapWorld, *, p_passable: float, c_new: Mapping[XY, float] | None = None
) -> Any:
    """The map: walls, obstacles, candidates (coloured by ``c_new`` where given), the gate
    shaded by ``p_passable``, start and goal. Returns the candidates' colour mapping, if any."""
    import matplotlib as mpl  # noqa: PLC0415

    built = world.map2d
    x, y = built.boundary.exterior.xy
    ax.fill(x, y, facecolor="white", edgecolor="black", linewidth=1.2)
    for obstacle in built.obstacles:
        ox, oy = obstacle.exterior.xy
        ax.fill(ox, oy, facecolor="0.75", edgecolor="0.4", linewidth=0.6)
    candidates = np.asarray(built.candidates)
    ax.plot(candidates[:, 0], candidates[:, 1], ".", color="0.6", markersize=2)
    shading = None
    if c_new:
        points = np.asarray(list(c_new), dtype=np.float64)
        shading = ax.scatter(points[:, 0], points[:, 1], c=list(c_new.values()), s=9,
                             cmap=C_NEW_COLOURS, zorder=2)  # fmt: skip
    gate = built.gates[world.gate]
    colour = mpl.colormaps[GATE_COLOURS](p_passable)
    ax.plot(gate.jambs[:, 0], gate.jambs[:, 1], "-", color=colour, linewidth=4, zorder=3)
    ax.plot(gate.jambs[:, 0], gate.jambs[:, 1], "-", color="k", linewidth=0.5, zorder=3)
    ax.plot(*gate.entry, "o", color="tab:red", markersize=4)
    middle = gate.jambs.mean(axis=0)
    ax.annotate(f"P(pass) {p_passable:.2f}", middle, xytext=(4, 4), textcoords="offset points",
                fontsize=7, color="0.2")  # fmt: skip
    ax.plot(*built.start, "s", color="tab:blue", markersize=6)
    ax.plot(*built.goal, "*", color="tab:green", markersize=10)
    ax.set_aspect("equal")
    ax.tick_params(labelsize=7)
    return shading


def _draw_fss(ax: Any, result: MissionResult[XY]) -> None:
    """A ring round each candidate that was in an FSS, darker the later it left it."""
    log = result.cycle_log
    if not log:
        return
    last_seen: dict[XY, int] = {}
    for i, record in enumerate(log):
        for point in record.fss:
            last_seen[point] = i
    points = np.asarray(list(last_seen), dtype=np.float64)
    darkness = np.asarray(list(last_seen.values()), dtype=np.float64) / max(len(log) - 1, 1)
    grey = np.repeat((0.85 - 0.75 * darkness)[:, None], 3, axis=1)
    ax.scatter(points[:, 0], points[:, 1], s=30, facecolors="none", edgecolors=grey,
               linewidths=0.8, zorder=2)  # fmt: skip


def _draw_path(ax: Any, result: MissionResult[XY], world: MapWorld) -> None:
    """Each leg of the path along the world's shortest path (the gate's route for the last
    leg of a mission through the gate), shaded by time."""
    if not result.path:
        return
    span = max(result.path[-1][0] - result.path[0][0], 1e-9)
    for leg in legs(result, world):
        level = (leg.start - result.path[0][0]) / span
        ax.plot(leg.line[:, 0], leg.line[:, 1], "-", color=(0.1, 0.2 + 0.6 * level, 0.9), lw=1.6)
    ax.plot(*result.path[-1][1], "D", color="tab:purple", markersize=5)


def draw_looks(ax: Any, looks: Sequence[Observation[XY]]) -> None:
    """A star at each look, with the letter of its outcome (:data:`OUTCOME_MARK`)."""
    for look in looks:
        ax.plot(*look.position, "*", color="tab:orange", markersize=11, markeredgecolor="k",
                zorder=4)  # fmt: skip
        ax.annotate(OUTCOME_MARK[look.classification], look.position, xytext=(5, -9),
                    textcoords="offset points", fontsize=8, weight="bold")  # fmt: skip
