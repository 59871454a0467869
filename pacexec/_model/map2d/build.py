"""Building a :class:`~.model.Map2D` once per map: free space, gates, candidates, the tables.

Split out of :mod:`.model` so that the map reads as its queries; everything here runs once.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
import shapely
from numpy.typing import NDArray
from scipy.special import ndtri
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from ..._errors import ScenarioError
from .geometry import (
    check_jambs,
    free_space,
    gate_axes,
    given_normal,
    sight_space,
    walls_polygon,
)
from .lattice import lattice_points
from .model import POSITION_TOLERANCE, Gate, Map2D, Observations
from .paths import SIGHT_TOLERANCE, VisibilityGraph, min_plus
from .spec import DEFAULT_P_PASSABLE, DEFAULT_SPACING, SECTION, MapSpec, map_spec_from_dict
from .vision import visible, vision_noise

__all__ = ["build_map2d", "distance_tables", "load_map2d"]

FloatArray = NDArray[np.float64]


# -- building -------------------------------------------------------------------------------


def load_map2d(data: Mapping[str, Any], *, spacing: float = DEFAULT_SPACING) -> Map2D:
    """A built map from a dict shaped like a scenario's ``world2d:`` section."""
    return build_map2d(map_spec_from_dict(data), spacing=spacing)


def build_map2d(spec: MapSpec, *, spacing: float = DEFAULT_SPACING) -> Map2D:
    """Build and check a map; every refusal is a ScenarioError naming the field."""
    if not (math.isfinite(spacing) and spacing > 0.0):
        raise ScenarioError("planner.spacing", f"must be a positive number; got {spacing!r}")
    boundary, obstacles = walls_polygon(spec)
    check_jambs(spec, boundary, obstacles)
    sight = sight_space(boundary, obstacles)
    shapely.prepare(sight)
    free = free_space(spec, boundary, obstacles)
    graph = VisibilityGraph.build(free)
    start = np.asarray(spec.start, dtype=np.float64)
    goal = np.asarray(spec.goal, dtype=np.float64)
    _check_in_free_space(
        spec, "start", point=start, region=graph.region, walls=(boundary, obstacles)
    )
    _check_in_free_space(spec, "goal", point=goal, region=graph.region, walls=(boundary, obstacles))
    # The start's part of free space: everything the robot can reach with every gate closed.
    reachable = _part_containing(free, start)
    if not shapely.covers(reachable, shapely.points(goal)):
        raise ScenarioError(
            f"{SECTION}.goal",
            "no hallway route: the goal cannot be reached from the start with every gate closed",
        )
    gates = _gates(spec, graph, free, start)
    lattice = lattice_points(spec.start, spacing, boundary.bounds)
    inside = shapely.contains_xy(reachable, lattice[:, 0], lattice[:, 1]) | shapely.intersects_xy(
        reachable.boundary, lattice[:, 0], lattice[:, 1]
    )
    lattice = lattice[inside]
    sees = np.zeros(len(lattice), dtype=bool)
    for g in gates:
        sees |= visible(lattice, g.midpoint, g.normal, spec.vision, sight)
    points = [lattice[sees]]
    entry_of = [np.full(int(sees.sum()), -1, dtype=np.intp)]
    for g in gates:
        sees_a_gate = any(
            visible(g.entry, h.midpoint, h.normal, spec.vision, sight)[0] for h in gates
        )
        if not (sees_a_gate and shapely.covers(reachable, shapely.points(g.entry))):
            continue
        same = np.flatnonzero(np.hypot(*(points[0] - g.entry).T) <= POSITION_TOLERANCE)
        if len(same):
            entry_of[0][same[0]] = g.index
        else:
            points.append(g.entry[None, :])
            entry_of.append(np.asarray([g.index], dtype=np.intp))
    candidates = np.vstack(points)
    candidate_entry = np.concatenate(entry_of)
    observations = _observations(spec, gates, candidates, sight)
    if len(observations) == 0:
        raise ScenarioError(
            f"{SECTION}.gates",
            "no candidate point sees a gate: no lattice point the start can reach, nor any "
            f"entry, lies within vision.range = {spec.vision.range:g} m and "
            f"vision.max_angle_deg = {spec.vision.max_angle_deg:g} of a gate in clear sight",
        )
    keys = np.vstack([candidates, start, goal, *(g.entry for g in gates), *(g.exit for g in gates)])
    to_vertices, table = distance_tables(graph, keys)
    key_index: dict[tuple[float, float], int] = {}
    for i, (x, y) in enumerate(keys):
        key_index.setdefault((float(x), float(y)), i)
    for array in (start, goal, candidates, candidate_entry, keys, table, to_vertices):
        array.setflags(write=False)  # a built map never changes, its arrays neither
    return Map2D(
        spec=spec,
        spacing=spacing,
        boundary=boundary,
        obstacles=obstacles,
        free_space=free,
        sight_space=sight,
        graph=graph,
        gates=gates,
        start=start,
        goal=goal,
        candidates=candidates,
        candidate_entry=candidate_entry,
        observations=observations,
        points=keys,
        table=table,
        _to_vertices=to_vertices,
        _key_index=key_index,
    )


def distance_tables(graph: VisibilityGraph, keys: FloatArray) -> tuple[FloatArray, FloatArray]:
    """d(key, vertex) (K, V) and the key-to-key table (K, K), symmetric with a zero diagonal."""
    sight = graph.sight_weights(keys)
    to_vertices, _ = min_plus(sight, graph.distances)
    via, _ = min_plus(to_vertices, sight.T)
    table = np.minimum(via, graph.direct_among(keys))
    # Sums taken in the other order differ in the last bit; one value per pair.
    table = np.minimum(table, table.T)
    np.fill_diagonal(table, 0.0)
    return to_vertices, table


def _check_in_free_space(
    spec: MapSpec,
    name: str,
    *,
    point: FloatArray,
    region: BaseGeometry,
    walls: tuple[Polygon, tuple[Polygon, ...]],
) -> None:
    boundary, obstacles = walls
    if shapely.covers(region, shapely.points(point)):
        return
    where = f"{SECTION}.{name}"
    shown = point.tolist()
    if not boundary.covers(shapely.points(point)):
        raise ScenarioError(where, f"{shown} lies outside the boundary")
    for i, obstacle in enumerate(obstacles):
        if obstacle.covers(shapely.points(point)):
            raise ScenarioError(where, f"{shown} lies inside obstacles[{i}]")
    raise ScenarioError(
        where,
        f"{shown} is not in free space: closer than robot_width / 2 = "
        f"{spec.robot_width / 2:g} m to a wall, an obstacle or a closed gate",
    )


def _part_containing(free: BaseGeometry, point: FloatArray) -> BaseGeometry:
    """The connected part of free space that holds ``point`` (buffered by the tolerance)."""
    target = shapely.points(point)
    for part in shapely.get_parts(free):
        grown = part.buffer(SIGHT_TOLERANCE, join_style="mitre")
        if shapely.covers(grown, target):
            shapely.prepare(grown)
            return grown
    raise AssertionError("the point was checked to lie in free space")  # pragma: no cover


def _gates(
    spec: MapSpec, graph: VisibilityGraph, free: BaseGeometry, start: FloatArray
) -> tuple[Gate, ...]:
    midpoints, perpendiculars = gate_axes(spec)
    d_exact = spec.vision.d_exact
    gates: list[Gate] = []
    for j, gate in enumerate(spec.gates):
        where = f"{SECTION}.gates[{j}]"
        m = midpoints[j]
        normal = given_normal(spec, j, perpendiculars[j])
        if normal is None:
            sides = np.vstack([m + d_exact * perpendiculars[j], m - d_exact * perpendiculars[j]])
            via, _ = min_plus(
                min_plus(graph.sight_weights(start), graph.distances)[0],
                graph.sight_weights(sides).T,
            )
            reach = np.minimum(via, graph.direct(start, sides))[0]
            if not np.isfinite(reach).any():
                raise ScenarioError(
                    where,
                    f"gate {gate.name!r}: the start reaches neither side of the gate "
                    f"(m +- d_exact n, d_exact = {d_exact:g} m, lie outside its free space)",
                )
            sign = 1.0 if reach[0] <= reach[1] else -1.0
            normal = sign * perpendiculars[j] + 0.0  # + 0.0: no -0.0 in a printed normal
        entry, exit_ = m + d_exact * normal, m - d_exact * normal
        for label, point in (("entry", entry), ("exit", exit_)):
            if not shapely.covers(graph.region, shapely.points(point)):
                raise ScenarioError(
                    where,
                    f"gate {gate.name!r}: its {label} {point.round(6).tolist()} (d_exact = "
                    f"{d_exact:g} m from the midpoint) is not in free space; a larger "
                    "vision.d_exact, or a gap with room on both sides, is needed",
                )
        p = DEFAULT_P_PASSABLE if gate.p_passable is None else gate.p_passable
        mu0 = gate.mu0 if gate.mu0 is not None else spec.robot_width + gate.sigma0 * float(ndtri(p))
        for array in (m, normal, entry, exit_):
            array.setflags(write=False)
        gates.append(
            Gate(
                index=j,
                name=gate.name,
                jambs=np.asarray(gate.jambs, dtype=np.float64),
                midpoint=m,
                normal=normal,
                entry=entry,
                exit=exit_,
                mu0=mu0,
                sigma0=gate.sigma0,
            )
        )
    return tuple(gates)


def _observations(
    spec: MapSpec, gates: tuple[Gate, ...], candidates: FloatArray, sight: BaseGeometry
) -> Observations:
    sees = np.stack(
        [visible(candidates, g.midpoint, g.normal, spec.vision, sight) for g in gates], axis=1
    )
    noise = np.stack(
        [vision_noise(candidates, g.midpoint, g.normal, spec.vision) for g in gates], axis=1
    )
    point, gate = np.nonzero(sees)  # row-major: by candidate, then gate
    return Observations(
        point=point.astype(np.intp), gate=gate.astype(np.intp), noise=noise[point, gate]
    )
