"""A map's candidates for the plan forest: the looks at one gate (docs/model.md, section 8).

The forest plans for one gate here. Its candidates are the map's candidate points that see the
gate with a noisy look, in the map's order, and the gate's entry e last (the exact look: the
feasible plan goes there). A candidate within d_exact of the gate, other than the entry, would
be a second exact point; it is left out (the entry is the exact look the plans use).

A node at any candidate may look next at every noisy candidate (looks in place included:
"ahead of the robot" has no meaning in 2-D), nearest first, so that a tie keeps the nearer
point. Passing via the next point x' costs d(x, x')/v_max + pass(x'), which the kernel adds as
given; on a line it would fold into pass(x).

Distances come from the map's key-point table (every candidate is a key point), so they agree
to the bit with :meth:`~.model.Map2D.distances`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from numpy.typing import NDArray

from ..candidates import CandidateTables, FloatArray, IntArray
from ..limits import finite_number
from .model import GateRef, Map2D

__all__ = ["MapSpace", "map_space"]

XY = tuple[float, float]


@dataclass(frozen=True, slots=True, eq=False)
class MapSpace:
    """A map's :class:`~pacexec._model.candidates.CandidateSpace` for one gate."""

    map: Map2D
    gate: int
    tables: CandidateTables

    @property
    def time_unit(self) -> float:
        """d(start, entry) / v_max."""
        entry = self.map.entry_indices[self.gate]
        return float(self.map.table[self.map.start_index, entry] / self.map.spec.v_max)

    def point(self, index: int) -> XY:
        """Candidate ``index`` as an (x, y) pair."""
        x, y = self.tables.points[index]
        return (float(x), float(y))

    def first_looks(self, origin: XY) -> IntArray:
        """Every candidate the robot can reach from ``origin`` (nothing is passed in 2-D)."""
        every = np.arange(self.tables.n, dtype=np.intp)
        reach = np.isfinite(self.distances_from(origin, every))
        reach[-1] = True
        return every[reach]

    def distances_from(self, origin: XY, indices: IntArray) -> FloatArray:
        """d(origin, candidate) [m] for each of ``indices``."""
        return np.asarray(self.map.distances(origin, self.tables.points[indices])[0])

    def unpassed(self, position: XY, indices: IntArray) -> NDArray[np.bool_]:
        """Every one: nothing is behind the robot on a map."""
        return np.ones(len(indices), dtype=bool)

    def unpassed_after(
        self, position: XY, indices: IntArray, heading: XY | None, drive: float
    ) -> NDArray[np.bool_]:
        """Every one: nothing is behind the robot on a map, however far it drives."""
        return np.ones(len(indices), dtype=bool)

    def neighbours(self, index: int) -> IntArray:
        """The candidates within 1.5 lattice spacings of candidate ``index`` (its lattice
        neighbours, diagonals included; the entry's nearest lattice points)."""
        points = self.tables.points
        near = np.hypot(*(points - points[index]).T) <= 1.5 * self.map.spacing
        near[index] = False
        return np.flatnonzero(near).astype(np.intp)

    def hallway_time(self, position: XY) -> float:
        """d(position, goal) / v_max with every gate closed."""
        return float(self.map.detour_cost(position)[0])

    def exact_distance_from(self, origin: XY) -> float:
        """d(origin, entry) [m]."""
        return self.map.distance(origin, self.tables.points[-1])

    def origin_point(self, origin: object, name: str) -> XY:
        """``origin`` must be a point (x, y) in free space, joined to the gate's entry."""
        pair = tuple(origin) if isinstance(origin, (tuple, list, np.ndarray)) else ()
        xy = [finite_number(v) for v in pair]
        x, y = xy if len(xy) == 2 else (None, None)
        if x is None or y is None:
            raise ValueError(f"{name} must be a point (x, y) of finite numbers; got {origin!r}")
        inside = shapely.covers(self.map.free_space, shapely.points(x, y))
        if not (inside and math.isfinite(self.exact_distance_from((x, y)))):
            raise ValueError(
                f"{name} must lie in the map's free space, joined to the gate's entry; got {origin}"
            )
        return (x, y)


def map_space(world2d: Map2D, gate: GateRef = 0) -> MapSpace:
    """The candidates of ``world2d`` for planning about ``gate`` (module docstring)."""
    j = world2d.gate_index(gate)
    entry = world2d.gates[j].entry
    looks = world2d.observations
    at_gate = looks.gate == j
    noisy = looks.point[at_gate & (looks.noise > 0.0)]
    noise = looks.noise[at_gate & (looks.noise > 0.0)]
    rows = np.concatenate([noisy, [world2d.entry_indices[j]]]).astype(np.intp)
    points = np.vstack([world2d.candidates[noisy], entry[None, :]])
    table = world2d.table[np.ix_(rows, rows)]
    v_max = world2d.spec.v_max
    n = len(rows)
    goal = world2d.goal_index
    pass_ = np.asarray(world2d.pass_cost(points, j), dtype=np.float64)
    detour = np.asarray(world2d.table[rows, goal] / v_max, dtype=np.float64)
    noisy_n = n - 1
    # every node's next points: the noisy candidates, nearest first (stable: the map's order
    # among equals)
    order = np.argsort(table[:, :noisy_n], axis=1, kind="stable")
    start = np.arange(n + 1, dtype=np.intp) * noisy_n
    action = order.ravel().astype(np.intp)
    owner = np.repeat(np.arange(n, dtype=np.intp), noisy_n)
    distance = table[owner, action]
    tables = CandidateTables(
        points=points,
        noise=np.concatenate([noise, [0.0]]),
        pass_=pass_,
        detour=detour,
        to_exact=np.asarray(table[:, -1], dtype=np.float64),
        action_start=start,
        action=action,
        action_distance=distance,
        action_pass=distance / v_max + pass_[action],
    )
    return MapSpace(world2d, j, tables)
