"""A 2-D mission played as an animated GIF (``--animate FILE.gif`` of a ``world2d:`` scenario).

A frame per report the executive read, per look and per mission end (thinned evenly beyond
``max_frames``), one panel a mission, at most three a row. Each frame shows the map (the gate
shaded by the robot's P(passable) at that moment), the FSS of the last report read (rings; p*
filled), the consistency target it headed for (a cross), the path driven so far, the robot, and
the looks made, each with its outcome. The title of a panel gives the time, the episode and
cycle, the FSS's size and the executive's case.

Frames are drawn with matplotlib's Agg canvas and written with Pillow (matplotlib's own
dependency), to a temporary file moved into place, as every output of pacexec.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._executive import MissionResult
from .._model.map2d import MapWorld
from .map_state import MomentOfMission, frame_times, legs, moment
from .outputs import AtomicOutput
from .plot import require_matplotlib
from .plot_map import draw_looks, draw_map, legend_handles

__all__ = ["DEFAULT_MAX_FRAMES", "animate_map_missions"]

XY = tuple[float, float]
#: Enough for every report of a mission on the shipped maps; a longer one is thinned.
DEFAULT_MAX_FRAMES = 240


def animate_map_missions(
    results: Sequence[MissionResult[XY]],
    world: MapWorld,
    path: str | Path,
    *,
    title: str | None = None,
    c_new: Mapping[XY, float] | None = None,
    frame_seconds: float = 0.25,
    max_frames: int = DEFAULT_MAX_FRAMES,
) -> Path:
    """Write the missions as a GIF at ``path`` (module docstring); returns the path.

    ``frame_seconds`` is how long each frame shows (the last one three times as long);
    ``c_new`` colours the candidates, as on the chart (:func:`~.plot_map.cycle_zero_c_new`)."""
    if not results:
        raise ValueError("animate_map_missions: no mission to animate")
    if not (frame_seconds > 0.0 and math.isfinite(frame_seconds)):
        raise ValueError(f"frame_seconds: must be a positive number, got {frame_seconds!r}")
    if max_frames < 2:
        raise ValueError(f"max_frames: must be at least 2, got {max_frames!r}")
    matplotlib = require_matplotlib()
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: PLC0415
    from PIL import Image  # noqa: PLC0415 (matplotlib's dependency)

    routes = [legs(r, world) for r in results]
    times = frame_times(results, max_frames)
    columns = min(3, len(results))
    rows = math.ceil(len(results) / columns)
    legend_rows = 2 if columns > 1 else 4
    below = 0.35 + 0.16 * legend_rows  # inches: the legend under the panels
    height = 3.6 * rows + 0.6 + below
    figure = matplotlib.figure.Figure(figsize=(max(4.6 * columns, 6.0), height))
    canvas: Any = FigureCanvasAgg(figure)  # matplotlib's canvas is untyped
    images = []
    for time in times:
        figure.clear()
        axes = figure.subplots(rows, columns, squeeze=False).ravel()
        for ax in axes[len(results) :]:
            ax.set_visible(False)
        for ax, result, route in zip(axes, results, routes, strict=False):
            _draw_frame(ax, world, result.strategy, moment(result, world, time, route), c_new)
        handles = legend_handles(bool(c_new), animated=True)
        figure.legend(handles=handles, loc="lower center", fontsize=6, frameon=False,
                      ncol=math.ceil(len(handles) / legend_rows))  # fmt: skip
        figure.subplots_adjust(bottom=below / height, top=1 - (0.85 if title else 0.6) / height,
                               wspace=0.12, hspace=0.4)  # fmt: skip
        if title:
            figure.suptitle(title, fontsize=10)
        canvas.draw()
        rgba = np.asarray(canvas.buffer_rgba())
        images.append(Image.fromarray(rgba[:, :, :3]).quantize(colors=128))
    milliseconds = [round(1000 * frame_seconds)] * len(images)
    milliseconds[-1] *= 3
    out = Path(path)
    with AtomicOutput(out, binary=True) as handle:
        images[0].save(handle, format="GIF", save_all=True, append_images=images[1:],
                       duration=milliseconds, loop=0)  # fmt: skip
    return out


def _draw_frame(
    ax: Any,
    world: MapWorld,
    strategy: str,
    now: MomentOfMission,
    c_new: Mapping[XY, float] | None,
) -> None:
    draw_map(ax, world, p_passable=now.p_passable, c_new=c_new)
    record = now.record
    if record is not None and record.fss and not now.ended:
        fss = np.asarray(record.fss, dtype=np.float64)
        ax.scatter(fss[:, 0], fss[:, 1], s=30, facecolors="none", edgecolors="0.3",
                   linewidths=0.8, zorder=2)  # fmt: skip
        if record.p_star is not None:
            ax.plot(*record.p_star, "o", color="0.3", markersize=6, zorder=3)
        if record.target is not None:
            ax.plot(*record.target, "x", color="tab:red", markersize=8, mew=2, zorder=4)
    line = now.travelled
    ax.plot(line[:, 0], line[:, 1], "-", color=(0.1, 0.5, 0.9), lw=1.6, zorder=3)
    draw_looks(ax, now.looks)
    ax.plot(*now.position, "o", color="tab:blue", markersize=7, markeredgecolor="k", zorder=5)
    if now.ended:
        state = "end"
    elif record is None:
        state = "planning"
    else:
        state = (f"episode {record.episode} cycle {record.cycle}: FSS {len(record.fss)}, "
                 f"{record.case}")  # fmt: skip
    ax.set_title(f"{strategy}  t = {now.time:.2f} s\n{state}", fontsize=8)
