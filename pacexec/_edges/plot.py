"""Charts (the ``plot`` extra): the paper's Fig. 11, a time-distance chart of missions.

matplotlib is imported only when a chart is drawn, so pacexec works without it; drawing then
raises :class:`PlotExtraMissing` with the command that installs it. Charts are drawn on a
:class:`matplotlib.figure.Figure` directly, never through pyplot's global state, so an
application's own figures and backend are left alone.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Sequence
from itertools import pairwise
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .outputs import save_figure

if TYPE_CHECKING:
    from .._executive import MissionResult
    from .._model.world import World

__all__ = [
    "PlotExtraMissing",
    "commit_points",
    "mission_figure",
    "plot_missions",
    "require_matplotlib",
    "require_pyplot",
]

_INSTALL = "pip install 'pacexec[plot]', or from a clone pip install '.[plot]'"


class PlotExtraMissing(ImportError):  # noqa: N818  (it names the situation, like ImportError)
    """matplotlib is not installed: charts need the ``plot`` extra."""


def require_matplotlib() -> Any:
    """``matplotlib`` with its ``figure`` module loaded, or :class:`PlotExtraMissing`.

    Every chart draws on a :class:`matplotlib.figure.Figure` of its own, so this is all a
    chart needs; a command calls it before its work to fail early with the install hint.
    """
    try:
        import matplotlib  # noqa: PLC0415
        import matplotlib.figure  # noqa: PLC0415
    except ImportError as exc:
        raise PlotExtraMissing(f"charts need the plot extra (matplotlib): {_INSTALL}") from exc
    return matplotlib


def require_pyplot() -> Any:
    """``matplotlib.pyplot``, or :class:`PlotExtraMissing` saying how to install it."""
    require_matplotlib()
    import matplotlib.pyplot as plt  # noqa: PLC0415

    return plt


def plot_missions(
    results: Sequence[MissionResult[float]],
    world: World,
    path: str | Path,
    *,
    title: str | None = None,
) -> Path:
    """Fig. 11: for each mission, the robot's position against time with each cycle's FSS.

    One panel per mission, at most three a row. The line is the robot's path (time upwards, position
    along the corridor to the right; the detour's hallway lies left of ``x0``). Each planner
    report is a grey strip from the first to the last FSS point at the time it was read, with
    a dot per point; strips are never taller than the time between reports, so ``hiding``'s
    reports, a fraction of a second apart, stay apart as thin strips, and the dots of reports
    closer than :data:`DOT_SPACING` of the mission are left out. A diamond marks where the
    robot committed: the last report of each planning episode. Stars mark observations,
    labelled with their outcome (each label goes to the first spot around its star where it
    overlaps no label placed before it). The legend below the panels says so.
    Returns the path written.
    """
    return save_figure(mission_figure(results, world, title=title), path)


def mission_figure(
    results: Sequence[MissionResult[float]], world: World, *, title: str | None = None
) -> Any:
    """The :class:`matplotlib.figure.Figure` that :func:`plot_missions` saves."""
    matplotlib = require_matplotlib()
    if not results:
        raise ValueError("nothing to plot: no missions")
    # At most PANELS_PER_ROW panels a row: nine side by side (--strategy all) were 4224 px wide.
    columns = min(len(results), PANELS_PER_ROW)
    rows = -(-len(results) // columns)
    fig = matplotlib.figure.Figure(figsize=(4.2 * columns + 0.6, 5.0 * rows), layout="constrained")
    grid = fig.subplots(rows, columns, squeeze=False, sharey=True)
    axes = [ax for row in grid for ax in row][: len(results)]
    for ax in [ax for row in grid for ax in row][len(results) :]:
        ax.set_visible(False)  # the last row's spare panels
    for ax, result in zip(axes, results, strict=True):
        _draw_mission(ax, result, world)
    for row in grid:
        row[0].set_ylabel("time [s]")
    fig.legend(handles=_legend_handles(matplotlib), loc="outside lower center",
               ncols=4 if len(results) > 1 else 1, fontsize=8, frameon=False)  # fmt: skip
    if title:
        fig.suptitle(title)
    _label_observations(fig, axes, results)
    return fig


#: The most mission panels in one row of a chart; more go on further rows.
PANELS_PER_ROW = 3
#: The least time between two reports whose FSS points are dotted, as a share of the mission:
#: ``hiding`` reads a report every fraction of a second, and their dots merged into a block.
DOT_SPACING = 0.012

#: The look of each element of a chart, shared by the drawing and its legend.
_ROBOT = {"color": "tab:blue", "lw": 1.6}
_FSS_STRIP = {"color": "0.6", "lw": 0}
_FSS_POINT = {"color": "0.35", "ms": 2.5}
_OBSERVATION = {"color": "tab:red", "ms": 9}
_COMMIT = {"color": "tab:green", "ms": 6, "mec": "black", "mew": 0.6}
#: The tallest FSS strip, as a share of the mission; never more than STRIP_GAP of the time to
#: the neighbouring reports (so that strips a fraction of a second apart do not merge).
STRIP_HEIGHT = 0.012
STRIP_GAP = 0.8


def _legend_handles(matplotlib: Any) -> list[Any]:
    import matplotlib.lines  # noqa: PLC0415
    import matplotlib.patches  # noqa: PLC0415

    return [
        matplotlib.lines.Line2D([], [], **_ROBOT, label="robot position"),
        matplotlib.patches.Patch(
            facecolor=_FSS_STRIP["color"], label="FSS at a planner report (dots: its points)"
        ),
        matplotlib.lines.Line2D(
            [], [], marker="D", ls="none", **_COMMIT, label="commit (an episode's last report)"
        ),
        matplotlib.lines.Line2D(
            [], [], marker="*", ls="none", **_OBSERVATION, label="observation and its outcome"
        ),
    ]


#: Where an observation's label may go, in order of preference: (offset [points], ha, va).
_LABEL_SPOTS = (
    ((4, -8), "left", "baseline"),  # below right: clear of the path, which leaves up and right
    ((-6, 0), "right", "center"),
    ((4, 6), "left", "bottom"),
    ((-5, 6), "right", "bottom"),
    ((-5, -8), "right", "top"),
)


def _label_observations(
    fig: Any, axes: Sequence[Any], results: Sequence[MissionResult[float]]
) -> None:
    """Each observation's outcome beside its star, at the first spot that overlaps no label.

    The figure is laid out first (its final limits and panel sizes), so that each label can be
    measured where it will be drawn.
    """
    agg: Any = importlib.import_module("matplotlib.backends.backend_agg")
    canvas = agg.FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    for ax, result in zip(axes, results, strict=True):
        placed: list[Any] = []
        for obs in result.observations:
            for spot, (offset, ha, va) in enumerate(_LABEL_SPOTS):
                text = ax.annotate(
                    obs.classification, (obs.position, obs.time), fontsize=7, xytext=offset,
                    textcoords="offset points", ha=ha, va=va,
                )  # fmt: skip
                box = text.get_window_extent(renderer)
                if not any(box.overlaps(other) for other in placed):
                    break
                if spot < len(_LABEL_SPOTS) - 1:  # nowhere free: the last spot stays
                    text.remove()
            placed.append(box)
    # Keep the layout the labels were measured in: saving would lay the figure out again.
    fig.set_layout_engine("none")


def commit_points(result: MissionResult[float]) -> list[tuple[float, float]]:
    """(position, time) where the robot committed: the last report of each planning episode.

    The executive commits on a report it has just read (or, when the planner runs out, right
    after its last one), so that report's position and time are the commitment's.
    """
    last: dict[int, tuple[float, float]] = {}
    for record in result.cycle_log:
        last[record.episode] = (record.position, record.time)
    return [last[episode] for episode in sorted(last)]


def _draw_mission(ax: Any, result: MissionResult[float], world: World) -> None:
    for x, label, ha in ((world.x0, "x0", "left"), (world.x_star, "x*", "right"),
                         (world.x_gate, "gate", "left")):  # fmt: skip
        ax.axvline(x, color="0.75", lw=0.8, ls="--")
        ax.annotate(
            f" {label} ", (x, 0.99), xycoords=("data", "axes fraction"), fontsize=7, ha=ha,
            va="top",
        )  # fmt: skip
    reports = [record for record in result.cycle_log if record.fss]
    instants = [record.time for record in reports]
    span = max(result.mission_time, 1.0)
    dotted = -math.inf  # the time of the last report whose points were dotted
    for i, record in enumerate(reports):
        lo, hi = min(record.fss), max(record.fss)
        # The time to the reports before and after (reports at the same instant share a row).
        gaps = [b - a for a, b in pairwise(instants[max(i - 1, 0) : i + 2]) if b > a]
        half = min([STRIP_HEIGHT * span, *(STRIP_GAP * g for g in gaps)]) / 2.0
        ax.fill_between([lo, hi], record.time - half, record.time + half, **_FSS_STRIP)
        if record.time - dotted >= DOT_SPACING * span:
            ax.plot(record.fss, [record.time] * len(record.fss), ".", **_FSS_POINT)
            dotted = record.time
    commits = commit_points(result)
    if commits:
        ax.plot(*zip(*commits, strict=True), "D", ls="none", gid="commit", zorder=3, **_COMMIT)
    times = [t for t, _x in result.path]
    positions = [x for _t, x in result.path]
    ax.plot(positions, times, **_ROBOT, label="robot")
    for obs in result.observations:
        ax.plot(obs.position, obs.time, "*", **_OBSERVATION)
    # The corridor fills the panel; a detour leaves it to the left, into the hallway.
    left, right = world.x0 - 0.05 * (world.x_gate - world.x0), world.x_gate + world.l_after
    ax.set_xlim(left, right + 0.02 * (right - left))
    if result.route == "detour":
        ax.annotate(
            "detour: into the hallway", (left, result.mission_time), fontsize=7,
            xytext=(4, 0), textcoords="offset points", va="top",
        )  # fmt: skip
    ax.set_xlabel("position [m]")
    ax.set_title(
        f"{result.strategy}: {result.mission_time:.1f} s, route {result.route or '-'}", fontsize=9
    )
    ax.grid(alpha=0.25)
