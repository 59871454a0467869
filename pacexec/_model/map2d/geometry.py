"""Free space and the gates' geometry, from a :class:`~.spec.MapSpec`.

The robot is a disc of diameter W, so the places its centre may be are the boundary shrunk by
W/2 minus the obstacles grown by W/2; a closed gate is its segment grown by W/2, which overlaps
the grown obstacles at both jambs and so seals the gap. Round joins make the growth the exact
Minkowski sum up to the arcs' chords (``ARC_SEGMENTS`` per quarter circle: a corner is cut by at
most W/2 (1 - cos(pi / (4 * ARC_SEGMENTS))), 1.7 mm for W = 0.7).

Sight ignores the robot's size and the gates: it is blocked only by the walls and obstacles
themselves.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry import LineString, Point, Polygon
from shapely.geometry.base import BaseGeometry

from ..._errors import ScenarioError
from .spec import SECTION, MapSpec

__all__ = [
    "ARC_SEGMENTS",
    "JAMB_TOLERANCE",
    "check_jambs",
    "free_space",
    "gate_axes",
    "given_normal",
    "sight_space",
    "walls_polygon",
]

FloatArray = NDArray[np.float64]

#: Segments per quarter circle of a grown corner.
ARC_SEGMENTS = 8
#: How far [m] a jamb may lie from an obstacle or wall edge and still be on it.
JAMB_TOLERANCE = 1e-6


def walls_polygon(spec: MapSpec) -> tuple[Polygon, tuple[Polygon, ...]]:
    """The boundary and obstacle polygons, each checked to be simple."""
    boundary = _simple_polygon(spec.boundary, f"{SECTION}.boundary")
    obstacles = tuple(
        _simple_polygon(o, f"{SECTION}.obstacles[{i}]") for i, o in enumerate(spec.obstacles)
    )
    for i, obstacle in enumerate(obstacles):
        if not boundary.intersects(obstacle):
            raise ScenarioError(f"{SECTION}.obstacles[{i}]", "lies outside the boundary")
    return boundary, obstacles


def _simple_polygon(points: tuple[tuple[float, float], ...], where: str) -> Polygon:
    polygon = Polygon(points)
    if not polygon.is_valid:
        reason = shapely.is_valid_reason(polygon)
        raise ScenarioError(where, f"the polygon is not simple (it crosses itself): {reason}")
    if polygon.area <= 0.0:
        raise ScenarioError(where, "the polygon has no area (its points lie on one line)")
    return polygon


def sight_space(boundary: Polygon, obstacles: tuple[Polygon, ...]) -> BaseGeometry:
    """Where the camera's line of sight may run: inside the walls, outside the obstacles."""
    if not obstacles:
        return boundary
    return boundary.difference(shapely.union_all(obstacles))


def free_space(spec: MapSpec, boundary: Polygon, obstacles: tuple[Polygon, ...]) -> BaseGeometry:
    """Where the robot's centre may be with every gate closed (Polygon or MultiPolygon)."""
    radius = spec.robot_width / 2.0
    shrunk = boundary.buffer(-radius, quad_segs=ARC_SEGMENTS)
    blocked = [o.buffer(radius, quad_segs=ARC_SEGMENTS) for o in obstacles]
    blocked += [LineString(g.jambs).buffer(radius, quad_segs=ARC_SEGMENTS) for g in spec.gates]
    free = shrunk.difference(shapely.union_all(blocked))
    if free.is_empty:
        raise ScenarioError(
            f"{SECTION}.robot_width",
            f"a robot of width {spec.robot_width:g} m fits nowhere in this map",
        )
    return shapely.normalize(free)


def check_jambs(spec: MapSpec, boundary: Polygon, obstacles: tuple[Polygon, ...]) -> None:
    """Refuse a gate whose jambs do not lie on an obstacle's or the boundary's edge."""
    edges = shapely.union_all([boundary.exterior, *(o.exterior for o in obstacles)])
    for i, gate in enumerate(spec.gates):
        for k, jamb in enumerate(gate.jambs):
            gap = edges.distance(Point(jamb))
            if gap > JAMB_TOLERANCE:
                raise ScenarioError(
                    f"{SECTION}.gates[{i}].jambs[{k}]",
                    f"gate {gate.name!r}: the jamb {list(jamb)} is {gap:.3g} m from the nearest "
                    "obstacle or wall edge; a jamb must lie on one",
                )


def gate_axes(spec: MapSpec) -> tuple[FloatArray, FloatArray]:
    """Per gate, its midpoint and a unit vector perpendicular to it, (G, 2) each; the
    perpendicular's sign is not yet the start's side (the map decides that)."""
    jambs = np.asarray([g.jambs for g in spec.gates], dtype=np.float64)  # (G, 2, 2)
    midpoints = jambs.mean(axis=1)
    along = jambs[:, 1] - jambs[:, 0]
    along /= np.linalg.norm(along, axis=1, keepdims=True)
    perpendicular = np.stack([-along[:, 1], along[:, 0]], axis=1)
    return midpoints, perpendicular


def given_normal(spec: MapSpec, gate: int, perpendicular: FloatArray) -> FloatArray | None:
    """The perpendicular with the sign of the gate's ``normal:``, or None if none was given."""
    normal = spec.gates[gate].normal
    if normal is None:
        return None
    dot = float(np.dot(perpendicular, normal)) / math.hypot(*normal)
    if abs(dot) < math.cos(math.radians(89.0)):
        raise ScenarioError(
            f"{SECTION}.gates[{gate}].normal",
            f"gate {spec.gates[gate].name!r}: the normal {list(normal)} runs along the gate "
            "instead of across it",
        )
    return np.asarray(perpendicular * math.copysign(1.0, dot), dtype=np.float64)
