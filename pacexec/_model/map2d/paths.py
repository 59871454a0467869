"""Shortest paths in free space: a visibility graph over its reflex vertices.

Why our own visibility graph with :mod:`scipy.sparse.csgraph`, not networkx or
extremitypathfinder: the planner wants whole distance tables (every candidate to every other,
to the start, the goal, the entries and exits), hundreds by hundreds, once per map. With the
vertex-to-vertex distances D of the graph (one all-pairs Dijkstra in C) and the weights A of
"key point p sees vertex u at |pu|", a table is a min-plus product A D A^T plus the direct
sightings, a few numpy sweeps. networkx is pure Python per edge and per query, and
extremitypathfinder answers one (start, goal) query at a time; both would cost seconds per map
where this costs a fraction (benchmarks/map2d_tables.py). shapely 2 tests the segments
(vectorised ``covers`` on a prepared polygon).

A shortest path in a polygonal domain bends only at reflex vertices of the free space (corners
that point into it), and a graph edge between two of them is useful only when it is tangent at
both ends; both prunings are exact and keep the graph small.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import shapely
from numpy.typing import NDArray
from scipy.sparse import coo_array
from scipy.sparse.csgraph import shortest_path
from shapely.geometry.base import BaseGeometry

__all__ = [
    "SIGHT_TOLERANCE",
    "TANGENT_TOLERANCE",
    "VisibilityGraph",
    "min_plus",
    "reflex_vertices",
    "segments_inside",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
BoolArray = NDArray[np.bool_]

#: How far [m] a segment may stray outside the free space and still count as inside it: a
#: segment that grazes a vertex, or runs along an edge, must not be lost to rounding.
SIGHT_TOLERANCE = 1e-9

#: The sine of the angle below which a point counts as on the line of an edge at a vertex
#: (the tangent test of a visibility-graph vertex; see ``_on_line_is_zero``).
TANGENT_TOLERANCE = 1e-9

#: Pairs tested per shapely call, to bound memory on big tables.
_CHUNK = 200_000
#: The largest min-plus product [elements] done in one broadcast rather than column by column.
_BROADCAST = 2_000_000

#: How many sight_weights rows a graph keeps before it forgets them all (a query of more
#: points than this is not kept: the planner's tables are computed once, where they are kept).
_ROWS_KEPT = 4096


def segments_inside(region: BaseGeometry, a: FloatArray, b: FloatArray) -> BoolArray:
    """For each row i, whether the segment a[i]-b[i] lies in ``region`` (prepared)."""
    a = np.asarray(a, dtype=np.float64).reshape(-1, 2)
    b = np.asarray(b, dtype=np.float64).reshape(-1, 2)
    out = np.empty(len(a), dtype=bool)
    for lo in range(0, len(a), _CHUNK):
        hi = lo + _CHUNK
        segment = np.stack([a[lo:hi], b[lo:hi]], axis=1)
        # A zero-length segment is not a valid LineString; it is inside iff its point is.
        same = np.all(segment[:, 0] == segment[:, 1], axis=1)
        lines = shapely.linestrings(segment)
        inside = shapely.covers(region, lines)
        if np.any(same):
            pts = segment[same, 0]
            inside[same] = shapely.covers(region, shapely.points(pts))
        out[lo:hi] = inside
    return out


def reflex_vertices(free: BaseGeometry) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The vertices of ``free`` whose interior angle exceeds 180 degrees, with their two ring
    neighbours: (vertex, previous, next), each (V, 2).

    Rings are oriented so that the free space lies on the left of every edge (exterior
    counter-clockwise, holes clockwise); a right turn is then a reflex corner.
    """
    oriented = shapely.orient_polygons(free, exterior_cw=False)
    rings: list[FloatArray] = []
    for polygon in shapely.get_parts(oriented):
        rings.append(np.asarray(polygon.exterior.coords, dtype=np.float64)[:-1])
        rings.extend(np.asarray(ring.coords, dtype=np.float64)[:-1] for ring in polygon.interiors)
    vertices, before, after = [], [], []
    for ring in rings:
        prev = np.roll(ring, 1, axis=0)
        nxt = np.roll(ring, -1, axis=0)
        turn = _cross(ring - prev, nxt - ring)
        reflex = turn < 0.0
        vertices.append(ring[reflex])
        before.append(prev[reflex])
        after.append(nxt[reflex])
    if not vertices:
        empty = np.zeros((0, 2))
        return empty, empty, empty
    return np.concatenate(vertices), np.concatenate(before), np.concatenate(after)


def _cross(u: FloatArray, v: FloatArray) -> FloatArray:
    return np.asarray(u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0], dtype=np.float64)


def _tangent_at(
    vertex: FloatArray, before: FloatArray, after: FloatArray, other: FloatArray
) -> BoolArray:
    """Whether the line from ``other`` through ``vertex`` leaves both ring neighbours of the
    vertex on one side (or on the line): only then can a shortest path bend at the vertex."""
    direction = vertex - other
    side_before = _on_line_is_zero(direction, before - vertex)
    side_after = _on_line_is_zero(direction, after - vertex)
    return np.asarray(side_before * side_after >= 0.0, dtype=bool)


def _on_line_is_zero(direction: FloatArray, edge: FloatArray) -> FloatArray:
    """The side of ``edge`` from the line along ``direction``: a cross product, 0 within
    :data:`TANGENT_TOLERANCE` of the line. A point on the line of a boundary edge (a robot
    driving along a grown corner's chords) would otherwise lose the vertex to the cross
    product's rounding, see no vertex at all and be infinitely far from everything."""
    side = _cross(direction, edge)
    scale = np.hypot(direction[..., 0], direction[..., 1]) * np.hypot(edge[..., 0], edge[..., 1])
    return np.asarray(np.where(np.abs(side) <= TANGENT_TOLERANCE * scale, 0.0, side))


def min_plus(left: FloatArray, right: FloatArray) -> tuple[FloatArray, IntArray]:
    """C[i, k] = min_j left[i, j] + right[j, k] and the argmin j (-1 where C is infinite)."""
    n, m = left.shape
    k = right.shape[1]
    if n * m * k <= _BROADCAST:
        # Small products (one query point against the graph): one broadcast beats a loop.
        total = left[:, :, None] + right[None, :, :]
        if m == 0:
            return np.full((n, k), np.inf), np.full((n, k), -1, dtype=np.intp)
        arg = np.argmin(total, axis=1)
        best = np.take_along_axis(total, arg[:, None, :], axis=1)[:, 0, :]
        return best, np.where(np.isfinite(best), arg, -1).astype(np.intp)
    best = np.full((n, k), np.inf)
    arg = np.full(best.shape, -1, dtype=np.intp)
    # Column by column, over the finite block only: a key point sees a few of the vertices,
    # so most of left and right is inf and would only be added to be thrown away.
    for j in range(m):
        rows = np.flatnonzero(np.isfinite(left[:, j]))
        cols = np.flatnonzero(np.isfinite(right[j]))
        if len(rows) == 0 or len(cols) == 0:
            continue
        block = np.ix_(rows, cols)
        candidate = left[rows, j][:, None] + right[j, cols][None, :]
        current = best[block]
        better = candidate < current
        if better.any():
            best[block] = np.where(better, candidate, current)
            arg[block] = np.where(better, j, arg[block])
    return best, arg


@dataclass(frozen=True, eq=False)
class VisibilityGraph:
    """The reflex vertices of a free space, all shortest distances between them, and the
    predecessors to read the paths back."""

    region: BaseGeometry
    vertices: FloatArray
    before: FloatArray
    after: FloatArray
    distances: FloatArray
    predecessors: IntArray
    _rows: dict[tuple[float, float], FloatArray] = field(default_factory=dict, repr=False)
    """:meth:`sight_weights` rows already found, by the point's coordinates: the executive asks
    about the robot's position many times a report (each row costs V sight tests)."""

    @classmethod
    def build(cls, free: BaseGeometry) -> VisibilityGraph:
        """The graph of ``free`` (a Polygon or MultiPolygon)."""
        region = free.buffer(SIGHT_TOLERANCE, join_style="mitre")
        shapely.prepare(region)
        vertices, before, after = reflex_vertices(free)
        count = len(vertices)
        i, j = np.triu_indices(count, k=1)
        useful = _tangent_at(vertices[i], before[i], after[i], vertices[j]) & _tangent_at(
            vertices[j], before[j], after[j], vertices[i]
        )
        i, j = i[useful], j[useful]
        seen = segments_inside(region, vertices[i], vertices[j])
        i, j = i[seen], j[seen]
        length = np.hypot(*(vertices[i] - vertices[j]).T)
        graph = coo_array((length, (i, j)), shape=(count, count)).tocsr()
        if count:
            dist, pred = shortest_path(graph, method="D", directed=False, return_predecessors=True)
        else:
            dist, pred = np.zeros((0, 0)), np.zeros((0, 0), dtype=np.intp)
        return cls(region, vertices, before, after, dist, np.asarray(pred, dtype=np.intp))

    def sight_weights(self, points: FloatArray) -> FloatArray:
        """(N, V): |p u| where point p sees vertex u and the path may bend there, else inf."""
        points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        if len(points) > _ROWS_KEPT:
            return self._sight_weights(points)
        keys = [(float(x), float(y)) for x, y in points]
        missing = [i for i, key in enumerate(keys) if key not in self._rows]
        if missing:
            if len(self._rows) + len(missing) > _ROWS_KEPT:
                self._rows.clear()  # a bounded memory: the rows of the last few reports
            for i, row in zip(missing, self._sight_weights(points[missing]), strict=True):
                row.flags.writeable = False
                self._rows[keys[i]] = row
        rows = [self._rows.get(key) for key in keys]
        if any(row is None for row in rows):  # cleared by another thread meanwhile
            return self._sight_weights(points)
        return np.array(rows, dtype=np.float64).reshape(len(points), len(self.vertices))

    def _sight_weights(self, points: FloatArray) -> FloatArray:
        n, v = len(points), len(self.vertices)
        weights = np.full((n, v), np.inf)
        if n == 0 or v == 0:
            return weights
        p_idx, u_idx = np.divmod(np.arange(n * v), v)
        tangent = _tangent_at(
            self.vertices[u_idx], self.before[u_idx], self.after[u_idx], points[p_idx]
        )
        p_idx, u_idx = p_idx[tangent], u_idx[tangent]
        seen = segments_inside(self.region, points[p_idx], self.vertices[u_idx])
        p_idx, u_idx = p_idx[seen], u_idx[seen]
        weights[p_idx, u_idx] = np.hypot(*(points[p_idx] - self.vertices[u_idx]).T)
        return weights

    def direct_among(self, points: FloatArray) -> FloatArray:
        """:meth:`direct` of the points with themselves, each pair tested once: (K, K)."""
        points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        i, k = np.triu_indices(len(points), k=1)
        seen = segments_inside(self.region, points[i], points[k]) if len(i) else np.zeros(0, bool)
        out = np.full((len(points), len(points)), np.inf)
        length = np.hypot(*(points[i[seen]] - points[k[seen]]).T)
        out[i[seen], k[seen]] = length
        out[k[seen], i[seen]] = length
        np.fill_diagonal(out, 0.0)
        return out

    def direct(self, a: FloatArray, b: FloatArray) -> FloatArray:
        """|a_i b_k| where a_i sees b_k, else inf: (N, K)."""
        a = np.asarray(a, dtype=np.float64).reshape(-1, 2)
        b = np.asarray(b, dtype=np.float64).reshape(-1, 2)
        i, k = np.divmod(np.arange(len(a) * len(b)), max(len(b), 1))
        seen = segments_inside(self.region, a[i], b[k]) if len(i) else np.zeros(0, bool)
        out = np.full((len(a), len(b)), np.inf)
        out[i[seen], k[seen]] = np.hypot(*(a[i[seen]] - b[k[seen]]).T)
        return out

    def vertex_path(self, u: int, v: int) -> FloatArray:
        """The vertices of the shortest path from vertex u to vertex v, both included."""
        order = [v]
        while order[-1] != u:
            step = int(self.predecessors[u, order[-1]])
            if step < 0:
                raise ValueError(f"vertex {v} cannot be reached from vertex {u}")
            order.append(step)
        return self.vertices[order[::-1]]
