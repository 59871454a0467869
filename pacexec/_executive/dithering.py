"""Two measures of dithering, read off a mission's path (issue 19; docs/model.md section 11).

A robot that dithers changes its mind while it plans: it turns back, or it wanders before it
finally looks. Both are measured on the robot's **search path**: the path it drove from the
start until its last observation began, or the whole path when it never looked (it took the
hallway without looking). What it drives after the last look is the decision carried out (a
detour may well start by turning round), not dithering.

- **Heading reversals**: the path is a polyline (the shortest path between successive
  waypoints, :meth:`~pacexec._model.map2d.MapWorld.path` on a map, a straight piece on the
  corridor). Its pieces shorter than ``min_segment`` (1 mm) are dropped, so a stop, a zero-length
  move or a rounding sliver carries no heading; a reversal is a turn of more than 90 degrees
  between two successive pieces that remain (their directions' dot product below
  ``-1e-9``, so a square corner of the map, 90 degrees to rounding, is none). A shortest path
  between two waypoints never reverses at one bend of a buffered map (its bends are the
  rounded corners' small angles), so the count is of the robot's changes of mind.
- **Search path ratio**: the search path's length over the shortest path from the start to
  where the robot finally looked (1 when it drove no farther than it had to; ``nan`` when it
  never looked, ``inf`` when it wandered and looked from the start).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["Dithering", "heading_reversals", "measure_dithering", "polyline_length"]

FloatArray = NDArray[np.float64]
PathLike = Sequence[Sequence[float]] | Sequence[float] | FloatArray
"""A polyline: (k, 2) points of a map, or the corridor's line positions."""

#: Pieces of the path shorter than this [m] carry no heading.
MIN_SEGMENT = 1e-3
#: A turn counts when cos(turn) is below this: over 90 degrees, beyond rounding.
_REVERSED = -1e-9


@dataclass(frozen=True, slots=True)
class Dithering:
    """The two measures of one mission (see the module)."""

    heading_reversals: int
    search_path: float
    """Length of the search path [m]."""
    search_shortest: float
    """Shortest path from the start to the last look [m]; ``nan`` when the robot never looked."""

    @property
    def search_path_ratio(self) -> float:
        """search_path / search_shortest; 1 for a robot that did not move before it looked at
        the start, ``inf`` when it moved and looked from the start, ``nan`` with no look."""
        return path_ratio(self.search_path, self.search_shortest)


def path_ratio(length: float, shortest: float) -> float:
    """length / shortest, with the limits of :attr:`Dithering.search_path_ratio`."""
    if math.isnan(shortest):
        return math.nan
    if shortest <= MIN_SEGMENT:
        return 1.0 if length <= MIN_SEGMENT else math.inf
    return length / shortest


def heading_reversals(polyline: PathLike, *, min_segment: float = MIN_SEGMENT) -> int:
    """Turns of more than 90 degrees between successive pieces of ``polyline`` ((k, 2) or (k,)),
    pieces shorter than ``min_segment`` dropped (module docstring)."""
    line = _as_xy(polyline)
    if len(line) < 3:
        return 0
    steps = np.diff(line, axis=0)
    lengths = np.hypot(steps[:, 0], steps[:, 1])
    kept = steps[lengths >= min_segment] / lengths[lengths >= min_segment, None]
    if len(kept) < 2:
        return 0
    cosines = np.einsum("ij,ij->i", kept[:-1], kept[1:])
    return int(np.count_nonzero(cosines < _REVERSED))


def polyline_length(polyline: PathLike) -> float:
    """The length of ``polyline`` [m]."""
    line = _as_xy(polyline)
    if len(line) < 2:
        return 0.0
    steps = np.diff(line, axis=0)
    return float(np.sum(np.hypot(steps[:, 0], steps[:, 1])))


def measure_dithering(
    world: Any,
    path: Sequence[tuple[float, Any]],
    looks_began: Sequence[float],
    look_points: Sequence[Any],
) -> Dithering:
    """The measures of a mission whose robot went through ``path`` ((time, point) waypoints)
    in ``world``; ``looks_began`` and ``look_points`` are when and where each observation began
    and was made (the last of them ends the search path)."""
    if look_points:
        until = looks_began[-1] if looks_began else math.inf
        waypoints = [point for t, point in path if t <= until]
        end = look_points[-1]
    else:
        waypoints = [point for _, point in path]
        end = None
    line = _drive(world, waypoints)
    length = polyline_length(line)
    shortest = math.nan
    if end is not None and path:
        shortest = float(world.distance(path[0][1], end))
    return Dithering(heading_reversals(line), length, shortest)


def _drive(world: Any, waypoints: Sequence[Any]) -> FloatArray:
    """The polyline the robot drove through ``waypoints`` (shortest paths between them)."""
    route = getattr(world, "path", None)
    pieces: list[FloatArray] = []
    for a, b in itertools.pairwise(waypoints):
        if a == b:
            continue
        piece = _as_xy(route(a, b)) if callable(route) else _as_xy([a, b])
        pieces.append(piece if not pieces else piece[1:])
    if not pieces:
        return _as_xy(list(waypoints[:1]))
    return np.concatenate(pieces)


def _as_xy(points: Any) -> FloatArray:
    """(k, 2) coordinates: pairs as they are, the corridor's line positions as (x, 0)."""
    array = np.asarray(points, dtype=np.float64)
    if array.size == 0:
        return np.zeros((0, 2))
    if array.ndim == 1:
        return np.column_stack([array, np.zeros_like(array)])
    return array.reshape(-1, 2)
