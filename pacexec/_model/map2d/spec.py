"""The plain values a 2-D map is made of, and the loader from a scenario's ``world2d:`` section.

Nothing here computes geometry: these are frozen dataclasses of floats and tuples, checked only
for what a field alone can get wrong (a number out of range, a point that is not two numbers).
What needs the whole map (a polygon that crosses itself, a start inside a desk, a gate whose
jambs touch nothing) is checked where the map is built, :class:`~.model.Map2D`. Every refusal is a
:class:`~pacexec._errors.ScenarioError` naming the dotted field, ``world2d.gates[1].jambs``.

The prior of a gate's width is given as ``mu0`` or as ``p_passable`` (at most one of them); with
neither, ``p_passable = 0.4`` as in the 1-D world.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from ..._errors import ScenarioError, excerpt

__all__ = [
    "DEFAULT_P_PASSABLE",
    "DEFAULT_SPACING",
    "MAP_FIELDS",
    "SECTION",
    "GateSpec",
    "MapSpec",
    "Point",
    "VisionSpec",
    "map_spec_from_dict",
]

#: A point of the plane [m].
Point = tuple[float, float]

#: The scenario section a map is read from; error fields start with it.
SECTION = "world2d"
#: The prior P(w > W) of a gate that gives neither mu0 nor p_passable (the 1-D world's default).
DEFAULT_P_PASSABLE = 0.4
#: The candidate lattice's spacing [m] when the planner gives none.
DEFAULT_SPACING = 0.5


@dataclass(frozen=True, slots=True)
class VisionSpec:
    """The camera: noise s = a * max(0, distance - d_exact)^n / cos(angle), within a range and a
    largest viewing angle (measured from the gate's normal)."""

    a: float = 0.01
    n: float = 2.0
    d_exact: float = 0.5
    range: float = 12.0
    max_angle_deg: float = 80.0


@dataclass(frozen=True, slots=True)
class GateSpec:
    """A gap between two jambs whose clear width w is uncertain, prior N(mu0, sigma0^2).

    ``normal`` (optional) points to the side the robot comes from; without it the map takes the
    side nearer the start.
    """

    name: str
    jambs: tuple[Point, Point]
    sigma0: float = 0.2
    mu0: float | None = None
    p_passable: float | None = None
    normal: Point | None = None


@dataclass(frozen=True, slots=True)
class MapSpec:
    """Everything a 2-D map is built from (metres, seconds), with section 8's defaults."""

    boundary: tuple[Point, ...]
    start: Point
    goal: Point
    gates: tuple[GateSpec, ...]
    obstacles: tuple[tuple[Point, ...], ...] = ()
    robot_width: float = 0.7
    v_max: float = 0.5
    t_obs: float = 2.0
    k: float = 2.0
    vision: VisionSpec = field(default_factory=VisionSpec)


# -- the loader -------------------------------------------------------------------------------

#: The fields of a map (a scenario's ``world2d:`` section takes the world's ``detour_now`` too).
MAP_FIELDS = (
    "boundary",
    "obstacles",
    "start",
    "goal",
    "gates",
    "robot_width",
    "v_max",
    "t_obs",
    "k",
    "vision",
)


def map_spec_from_dict(data: Mapping[str, Any], *, section: str = SECTION) -> MapSpec:
    """A :class:`MapSpec` from a plain dict shaped like a scenario's ``world2d:`` section.

    Unknown keys are refused (a misspelt ``obstacle:`` would otherwise be a map without desks);
    ``section`` is the prefix of the field names in error messages.
    """
    if not isinstance(data, Mapping):
        raise ScenarioError(section, f"expected a mapping of map fields; got {excerpt(data)}")
    _refuse_unknown(data, set(MAP_FIELDS), section)
    for required in ("boundary", "start", "goal", "gates"):
        if required not in data:
            raise ScenarioError(f"{section}.{required}", "is required")
    defaults = MapSpec(boundary=(), start=(0.0, 0.0), goal=(0.0, 0.0), gates=())
    obstacles_value = data.get("obstacles", [])
    if not isinstance(obstacles_value, Sequence) or isinstance(obstacles_value, str):
        raise ScenarioError(
            f"{section}.obstacles", f"expected a list of polygons; got {excerpt(obstacles_value)}"
        )
    gates_value = data["gates"]
    if not isinstance(gates_value, Sequence) or isinstance(gates_value, str) or not gates_value:
        raise ScenarioError(
            f"{section}.gates", f"expected a list of at least one gate; got {excerpt(gates_value)}"
        )
    gates = tuple(_gate(g, f"{section}.gates[{i}]") for i, g in enumerate(gates_value))
    names = [g.name for g in gates]
    for i, name in enumerate(names):
        if name in names[:i]:
            raise ScenarioError(f"{section}.gates[{i}].name", f"gate name {name!r} is used twice")
    return MapSpec(
        boundary=_polygon(data["boundary"], f"{section}.boundary"),
        obstacles=tuple(
            _polygon(o, f"{section}.obstacles[{i}]") for i, o in enumerate(obstacles_value)
        ),
        start=_point(data["start"], f"{section}.start"),
        goal=_point(data["goal"], f"{section}.goal"),
        gates=gates,
        robot_width=_number(
            data, "robot_width", defaults.robot_width, section, low=0.0, low_open=True
        ),
        v_max=_number(data, "v_max", defaults.v_max, section, low=0.0, low_open=True),
        t_obs=_number(data, "t_obs", defaults.t_obs, section, low=0.0),
        k=_number(data, "k", defaults.k, section, low=0.0, low_open=True),
        vision=_vision(data.get("vision", {}), f"{section}.vision"),
    )


def _refuse_unknown(data: Mapping[str, Any], known: set[str], where: str) -> None:
    for key in data:
        if key not in known:
            raise ScenarioError(
                f"{where}.{key}", f"unknown field; expected one of {', '.join(sorted(known))}"
            )


def _vision(data: Any, where: str) -> VisionSpec:
    if not isinstance(data, Mapping):
        raise ScenarioError(where, f"expected a mapping; got {excerpt(data)}")
    _refuse_unknown(data, {"a", "n", "d_exact", "range", "max_angle_deg"}, where)
    d = VisionSpec()
    return VisionSpec(
        a=_number(data, "a", d.a, where, low=0.0, low_open=True),
        n=_number(data, "n", d.n, where, low=0.0),
        d_exact=_number(data, "d_exact", d.d_exact, where, low=0.0),
        range=_number(data, "range", d.range, where, low=0.0, low_open=True),
        # cos(angle) divides the noise: 90 degrees would be a look along the gate's own line.
        max_angle_deg=_number(
            data, "max_angle_deg", d.max_angle_deg, where, low=0.0, high=90.0, high_open=True
        ),
    )


def _gate(data: Any, where: str) -> GateSpec:
    if not isinstance(data, Mapping):
        raise ScenarioError(where, f"expected a mapping with name and jambs; got {excerpt(data)}")
    _refuse_unknown(data, {"name", "jambs", "mu0", "p_passable", "sigma0", "normal"}, where)
    name = data.get("name")
    if not isinstance(name, str) or not name:
        raise ScenarioError(f"{where}.name", f"expected a non-empty string; got {excerpt(name)}")
    jambs_value = data.get("jambs")
    if not isinstance(jambs_value, Sequence) or len(jambs_value) != 2:
        raise ScenarioError(
            f"{where}.jambs", f"expected two points [[x, y], [x, y]]; got {excerpt(jambs_value)}"
        )
    jambs = (
        _point(jambs_value[0], f"{where}.jambs[0]"),
        _point(jambs_value[1], f"{where}.jambs[1]"),
    )
    if math.dist(*jambs) == 0.0:
        raise ScenarioError(f"{where}.jambs", f"the two jambs are the same point {jambs[0]}")
    mu0 = data.get("mu0")
    p_passable = data.get("p_passable")
    if mu0 is not None and p_passable is not None:
        raise ScenarioError(f"{where}.mu0", "give mu0 or p_passable, not both")
    normal = None if data.get("normal") is None else _point(data["normal"], f"{where}.normal")
    if normal is not None and math.hypot(*normal) == 0.0:
        raise ScenarioError(f"{where}.normal", "must not be the zero vector")
    return GateSpec(
        name=name,
        jambs=jambs,
        sigma0=_number(data, "sigma0", 0.2, where, low=0.0, low_open=True),
        mu0=None if mu0 is None else _number(data, "mu0", 0.0, where, low=0.0, low_open=True),
        p_passable=None
        if p_passable is None
        else _number(data, "p_passable", 0.0, where, low=0.0, low_open=True, high=1.0),
        normal=normal,
    )


def _polygon(value: Any, where: str) -> tuple[Point, ...]:
    if not isinstance(value, Sequence) or isinstance(value, str) or len(value) < 3:
        raise ScenarioError(where, f"expected a polygon of at least 3 [x, y]; got {excerpt(value)}")
    return tuple(_point(p, f"{where}[{i}]") for i, p in enumerate(value))


def _point(value: Any, where: str) -> Point:
    ok = (
        isinstance(value, Sequence)
        and not isinstance(value, str)
        and len(value) == 2
        and all(_is_finite_number(c) for c in value)
    )
    if not ok:
        raise ScenarioError(
            where, f"expected a point [x, y] of finite numbers; got {excerpt(value)}"
        )
    return (float(value[0]), float(value[1]))


def _is_finite_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _number(
    data: Mapping[str, Any],
    key: str,
    default: float,
    where: str,
    *,
    low: float = -math.inf,
    high: float = math.inf,
    low_open: bool = False,
    high_open: bool = True,
) -> float:
    value = data.get(key, default)
    if not _is_finite_number(value):
        raise ScenarioError(f"{where}.{key}", f"expected a finite number; got {excerpt(value)}")
    number = float(value)
    too_low = number <= low if low_open else number < low
    too_high = number >= high if high_open else number > high
    if too_low or too_high:
        left = "(" if low_open else "["
        right = ")" if high_open else "]"
        raise ScenarioError(
            f"{where}.{key}", f"must lie in {left}{low:g}, {high:g}{right}; got {number:g}"
        )
    return number
