"""The built 2-D map: free space, gates with entries and exits, candidates, distance tables.

A :class:`Map2D` is built once per map (:func:`build_map2d` from a :class:`~.spec.MapSpec`, or
:func:`load_map2d` from a scenario's ``world2d:`` dict) and never changes. Points are numpy
arrays ``[x, y]`` (metres); functions that take points accept one point, shape (2,), or many,
shape (N, 2), and answer per point. Costs are seconds (a distance over ``v_max``).

**Key points** are the points whose distances are tabled at build time, in this order:
the candidates (see below), the start, the goal, every entry, every exit (gate order).
``table[i, k]`` is d(points[i], points[k]) with every gate closed (inf where there is no path).
A query about a key point (its exact coordinates) reads the table; any other point costs one
sweep of sight tests against the graph's vertices.

**Candidates**: the lattice points (spacing, aligned to the start; rows of increasing y, then x)
that lie in the start's part of free space and see at least one gate, followed by each gate's
entry that is no lattice point already (gate order). An entry the start cannot reach with every
gate closed is no candidate. **Observations** are the (candidate, gate) pairs where the
candidate sees the gate, ordered by candidate, then gate, with their noise s_j(q).

**Routes with gates open.** With a set O of gates taken as open, a route may cross gate j in
O along the segment e_j-o_j (either way). ``route_cost(q, O)`` is the best route from q to the
goal; with O empty it is the hallway, ``detour_cost``. ``pass_cost(q, j, O)`` forces the
crossing of j: (d_O(q, e_j) + |e_j o_j| + d_O(o_j, goal)) / v_max, which with O empty is
section 8's formula. "The best route with every undecided gate closed" is ``route_cost(q, O)``
with O the gates known to be passable.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass, field
from typing import TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from .paths import VisibilityGraph, min_plus
from .spec import MapSpec
from .vision import visible, vision_noise

__all__ = [
    "POSITION_TOLERANCE",
    "Gate",
    "GateRef",
    "Map2D",
    "Observations",
    "Route",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
BoolArray = NDArray[np.bool_]

#: A gate by index (gate order of the map) or by name.
GateRef = int | str

#: Points closer than this [m] are one point (an entry on a lattice point is not repeated).
POSITION_TOLERANCE = 1e-9

#: How many polylines (and distances) a map keeps from :meth:`Map2D.path` (and
#: :meth:`Map2D.distance`) before it forgets them all.
_PATHS_KEPT = 1024

_Ends = tuple[float, float, float, float]
_Known = TypeVar("_Known")


def _ends(a: FloatArray, b: FloatArray) -> _Ends:
    return (float(a[0]), float(a[1]), float(b[0]), float(b[1]))


def _remembered(memory: dict[_Ends, _Known], key: _Ends, find: Callable[[], _Known]) -> _Known:
    """``memory[key]``, found by ``find`` the first time; a full memory is forgotten at once
    (bounded: the paths of the last few reports)."""
    known = memory.get(key)
    if known is None:
        known = find()
        if len(memory) >= _PATHS_KEPT:
            memory.clear()
        memory[key] = known
    return known


def _frozen(array: FloatArray) -> FloatArray:
    array.flags.writeable = False
    return array


@dataclass(frozen=True, eq=False)
class Gate:
    """A gate of the built map: where it is, which side the robot comes from, its prior."""

    index: int
    name: str
    jambs: FloatArray
    midpoint: FloatArray
    normal: FloatArray
    entry: FloatArray
    exit: FloatArray
    mu0: float
    sigma0: float

    @property
    def crossing(self) -> float:
        """|e_j o_j| [m], the straight drive through the gap."""
        return float(np.hypot(*(self.exit - self.entry)))


@dataclass(frozen=True, eq=False)
class Observations:
    """The candidate observations (point, gate), ordered by candidate then gate."""

    point: IntArray
    gate: IntArray
    noise: FloatArray

    def __len__(self) -> int:
        return len(self.point)


@dataclass(frozen=True, eq=False)
class Route:
    """One route to the goal: its length [m], time [s], the gates it crosses in order, and the
    polyline the robot follows (its first row the route's start, its last the goal)."""

    length: float
    seconds: float
    gates: tuple[int, ...]
    polyline: FloatArray


@dataclass(frozen=True, eq=False)
class Map2D:
    """A 2-D map, built and checked; see the module's docstring for the conventions."""

    spec: MapSpec
    spacing: float
    boundary: Polygon
    obstacles: tuple[Polygon, ...]
    free_space: BaseGeometry
    sight_space: BaseGeometry
    graph: VisibilityGraph
    gates: tuple[Gate, ...]
    start: FloatArray
    goal: FloatArray
    candidates: FloatArray
    candidate_entry: IntArray
    observations: Observations
    points: FloatArray
    table: FloatArray
    _to_vertices: FloatArray
    _key_index: Mapping[tuple[float, float], int]
    # What path() and distance() found, by the ends' coordinates: a criterion asks for the same
    # few a report, in the loop's thread (where its time delays the wall clock).
    _paths: dict[_Ends, FloatArray] = field(default_factory=dict, repr=False)
    _distances: dict[_Ends, float] = field(default_factory=dict, repr=False)

    def __repr__(self) -> str:
        gates = ", ".join(g.name for g in self.gates)
        return (
            f"Map2D(gates=[{gates}], candidates={self.n_candidates}, "
            f"observations={len(self.observations)}, vertices={len(self.graph.vertices)})"
        )

    # -- indices into points / table ------------------------------------------------------

    @property
    def n_candidates(self) -> int:
        """How many candidate points (the first rows of ``points``)."""
        return len(self.candidates)

    @property
    def start_index(self) -> int:
        """The start's row in ``points`` and ``table``."""
        return self.n_candidates

    @property
    def goal_index(self) -> int:
        """The goal's row in ``points`` and ``table``."""
        return self.n_candidates + 1

    @property
    def entry_indices(self) -> IntArray:
        """Each gate's entry's row in ``points`` and ``table``."""
        return self.n_candidates + 2 + np.arange(len(self.gates), dtype=np.intp)

    @property
    def exit_indices(self) -> IntArray:
        """Each gate's exit's row in ``points`` and ``table``."""
        return self.n_candidates + 2 + len(self.gates) + np.arange(len(self.gates), dtype=np.intp)

    def gate_index(self, gate: GateRef) -> int:
        """The index of a gate given by index or by name."""
        if isinstance(gate, str):
            for g in self.gates:
                if g.name == gate:
                    return g.index
            raise KeyError(f"no gate named {gate!r}; the gates are {[g.name for g in self.gates]}")
        if not 0 <= gate < len(self.gates):
            raise IndexError(f"gate index {gate} out of range 0..{len(self.gates) - 1}")
        return int(gate)

    def prior(self, gate: GateRef) -> tuple[float, float]:
        """(mu0, sigma0) of the gate's width [m]."""
        g = self.gates[self.gate_index(gate)]
        return g.mu0, g.sigma0

    # -- distances and paths --------------------------------------------------------------

    def key_distances(self, points: ArrayLike, columns: ArrayLike | None = None) -> FloatArray:
        """(N, K): d(p, key point k) for each point p; rows of the table for key points.

        ``columns`` (indices into ``points``) limits the answer to those key points, (N, C):
        a point that is no key point then costs sight tests against the graph's vertices and
        those C key points only (the consistency criterion asks about a few FSS points from
        many places along a path)."""
        pts = _as_points(points)
        cols = (
            np.arange(len(self.points), dtype=np.intp)
            if columns is None
            else np.asarray(columns, dtype=np.intp).reshape(-1)
        )
        out = np.empty((len(pts), len(cols)))
        unknown: list[int] = []
        for i, p in enumerate(pts):
            row = self._key_index.get((float(p[0]), float(p[1])))
            if row is None:
                unknown.append(i)
            else:
                out[i] = self.table[row, cols]
        if unknown:
            others = pts[unknown]
            via, _ = min_plus(self.graph.sight_weights(others), self._to_vertices[cols].T)
            out[unknown] = np.minimum(via, self.graph.direct(others, self.points[cols]))
        return out

    def key_index(self, point: ArrayLike) -> int | None:
        """The row of ``point`` in ``points`` and ``table`` (its exact coordinates), or None
        when it is no key point."""
        x, y = _as_points(point)[0]
        return self._key_index.get((float(x), float(y)))

    def distances(self, sources: ArrayLike, targets: ArrayLike) -> FloatArray:
        """(N, M): d(p, q) in free space with every gate closed, inf where no path joins them.

        When every target is a key point the answer comes from the table (the sources' rows, or
        one sweep for a source that is no key point), so it agrees with ``table`` to the bit.
        """
        src, dst = _as_points(sources), _as_points(targets)
        rows = [self._key_index.get((float(x), float(y))) for x, y in dst]
        if all(row is not None for row in rows):
            return self.key_distances(src, [row for row in rows if row is not None])
        graph = self.graph
        via_src, _ = min_plus(graph.sight_weights(src), graph.distances)
        via, _ = min_plus(via_src, graph.sight_weights(dst).T)
        return np.minimum(via, graph.direct(src, dst))

    def distance(self, p: ArrayLike, q: ArrayLike) -> float:
        """d(p, q) [m] with every gate closed (inf if no path joins them)."""
        a, b = _as_points(p)[0], _as_points(q)[0]
        return _remembered(self._distances, _ends(a, b), lambda: float(self.distances(a, b)[0, 0]))

    def path(self, p: ArrayLike, q: ArrayLike) -> FloatArray:
        """The shortest polyline from p to q with every gate closed, (k, 2), p and q included;
        its length is :meth:`distance` (ValueError if no path joins them)."""
        a, b = _as_points(p)[0], _as_points(q)[0]
        return _remembered(self._paths, _ends(a, b), lambda: _frozen(self._polyline(a, b))).copy()

    def _polyline(self, a: FloatArray, b: FloatArray) -> FloatArray:
        if np.array_equal(a, b):
            return np.asarray(a[None, :], dtype=np.float64).copy()
        graph = self.graph
        direct = graph.direct(a, b)[0, 0]
        from_a = graph.sight_weights(a)[0]
        to_b = graph.sight_weights(b)[0]
        total = from_a[:, None] + graph.distances + to_b[None, :]
        if total.size and np.min(total) < direct:
            u, v = np.unravel_index(int(np.argmin(total)), total.shape)
            return np.vstack([a, graph.vertex_path(int(u), int(v)), b])
        if math.isfinite(direct):
            return np.vstack([a, b])
        raise ValueError(f"no path joins {a.tolist()} and {b.tolist()} in free space")

    # -- costs ----------------------------------------------------------------------------

    def detour_cost(self, q: ArrayLike) -> FloatArray:
        """d(q, goal) / v_max with every gate closed: the hallway [s]."""
        return np.asarray(self.key_distances(q)[:, self.goal_index] / self.spec.v_max)

    def pass_cost(
        self, q: ArrayLike, gate: GateRef, open_gates: Collection[GateRef] = ()
    ) -> FloatArray:
        """(d_O(q, e_j) + |e_j o_j| + d_O(o_j, goal)) / v_max [s], O = ``open_gates``."""
        j = self.gate_index(gate)
        portals = self._portal_distances(open_gates)
        to_portals = self._to_portals(q)
        g = self.gates[j]
        to_entry = np.min(to_portals + portals[None, :, 1 + j], axis=1)
        exit_to_goal = portals[1 + len(self.gates) + j, 0]
        return np.asarray((to_entry + g.crossing + exit_to_goal) / self.spec.v_max)

    def route_cost(self, q: ArrayLike, open_gates: Collection[GateRef] = ()) -> FloatArray:
        """The best route's time from q to the goal [s], crossing only the gates in
        ``open_gates`` (none: the hallway)."""
        portals = self._portal_distances(open_gates)
        return np.asarray(
            np.min(self._to_portals(q) + portals[None, :, 0], axis=1) / self.spec.v_max
        )

    def route(self, q: ArrayLike, open_gates: Collection[GateRef] = ()) -> Route:
        """The best route from the point q to the goal through ``open_gates``, with its polyline
        (its time is :meth:`route_cost`)."""
        return self.route_to(q, self.goal, open_gates)

    def pass_route(
        self, q: ArrayLike, gate: GateRef, open_gates: Collection[GateRef] = ()
    ) -> Route:
        """The route of :meth:`pass_cost`: to e_j, through the gap to o_j, on to the goal."""
        j = self.gate_index(gate)
        g = self.gates[j]
        to_entry = self.route_to(q, g.entry, open_gates)
        onwards = self.route_to(g.exit, self.goal, open_gates)
        length = to_entry.length + g.crossing + onwards.length
        return Route(
            length=length,
            seconds=length / self.spec.v_max,
            gates=(*to_entry.gates, j, *onwards.gates),
            polyline=_join([to_entry.polyline, onwards.polyline]),
        )

    def route_to(
        self, q: ArrayLike, target: ArrayLike, open_gates: Collection[GateRef] = ()
    ) -> Route:
        """The best route from q to ``target`` crossing only ``open_gates`` (ValueError if
        there is none)."""
        a, b = _as_points(q)[0], _as_points(target)[0]
        length = self.distance(a, b)
        stops: list[int] = []
        if self._open_set(open_gates):
            portals, hop = self._portal_paths(open_gates)
            total = self._to_portals(a)[0][:, None] + portals + self._to_portals(b)[0][None, :]
            first, last = (int(i) for i in np.unravel_index(int(np.argmin(total)), total.shape))
            if total[first, last] < length:
                length = float(total[first, last])
                stops = [first]
                while stops[-1] != last:
                    stops.append(int(hop[stops[-1], last]))
        if not math.isfinite(length):
            raise ValueError(f"no route from {a.tolist()} to {b.tolist()}")
        if not stops:
            return Route(length, length / self.spec.v_max, (), self.path(a, b))
        points = self._portal_points()
        pieces = [self.path(a, points[stops[0]])]
        crossed: list[int] = []
        for s, t in itertools.pairwise(stops):
            gate = self._crossing(s, t, open_gates)
            if gate is None:
                pieces.append(self.path(points[s], points[t]))
            else:
                crossed.append(gate)
                pieces.append(np.vstack([points[s], points[t]]))
        pieces.append(self.path(points[stops[-1]], b))
        return Route(length, length / self.spec.v_max, tuple(crossed), _join(pieces))

    # -- vision ---------------------------------------------------------------------------

    def visible(self, q: ArrayLike, gate: GateRef) -> BoolArray:
        """Whether each point sees the gate (sight, range, viewing angle)."""
        g = self.gates[self.gate_index(gate)]
        return visible(_as_points(q), g.midpoint, g.normal, self.spec.vision, self.sight_space)

    def noise(self, q: ArrayLike, gate: GateRef) -> FloatArray:
        """s_j(q) [m] of a look from each point at the gate; inf where it does not see it."""
        g = self.gates[self.gate_index(gate)]
        pts = _as_points(q)
        s = vision_noise(pts, g.midpoint, g.normal, self.spec.vision)
        return np.asarray(np.where(self.visible(pts, gate), s, np.inf))

    # -- the small graph of gates ---------------------------------------------------------

    def _open_set(self, open_gates: Collection[GateRef]) -> frozenset[int]:
        return frozenset(self.gate_index(g) for g in open_gates)

    def _portal_points(self) -> FloatArray:
        """Goal, entries, exits: the nodes of the gate graph."""
        return self.points[self._portal_rows()]

    def _portal_rows(self) -> IntArray:
        return np.concatenate([[self.goal_index], self.entry_indices, self.exit_indices])

    def _to_portals(self, q: ArrayLike) -> FloatArray:
        return self.key_distances(q)[:, self._portal_rows()]

    def _crossing(self, a: int, b: int, open_gates: Collection[GateRef]) -> int | None:
        """The gate crossed by the hop between portals a and b, if it is an open gate's gap."""
        n = len(self.gates)
        for j in self._open_set(open_gates):
            if {a, b} == {1 + j, 1 + n + j}:
                return j
        return None

    def _portal_distances(self, open_gates: Collection[GateRef]) -> FloatArray:
        return self._portal_paths(open_gates)[0]

    def _portal_paths(self, open_gates: Collection[GateRef]) -> tuple[FloatArray, IntArray]:
        """All shortest distances between goal, entries and exits with ``open_gates``' gaps
        as extra edges, and the next hop (Floyd-Warshall on at most 2G + 1 nodes)."""
        rows = self._portal_rows()
        dist = self.table[np.ix_(rows, rows)].copy()
        n = len(self.gates)
        for j in self._open_set(open_gates):
            a, b = 1 + j, 1 + n + j
            gap = self.gates[j].crossing
            dist[a, b] = min(dist[a, b], gap)
            dist[b, a] = min(dist[b, a], gap)
        size = len(rows)
        hop = np.tile(np.arange(size, dtype=np.intp), (size, 1))
        for via in range(size):
            through = dist[:, via, None] + dist[None, via, :]
            better = through < dist
            dist = np.where(better, through, dist)
            hop = np.where(better, hop[:, via, None], hop)
        return dist, hop


def _as_points(points: ArrayLike) -> FloatArray:
    array = np.asarray(points, dtype=np.float64)
    if array.shape == (2,):
        return array[None, :]
    if array.ndim != 2 or array.shape[1] != 2:
        raise ValueError(f"expected a point [x, y] or an (N, 2) array; got shape {array.shape}")
    return array


def _join(pieces: list[FloatArray]) -> FloatArray:
    """Polylines end to start, the shared point once."""
    out: list[FloatArray] = []
    for piece in pieces:
        if len(piece) == 0:
            continue
        repeated = bool(out) and np.array_equal(out[-1][-1], piece[0])
        out.append(piece[1:] if repeated else piece)
    return np.vstack(out) if out else np.zeros((0, 2))
