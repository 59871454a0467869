"""A family of 2-D maps for learning the improvement predictor (docs/model.md, section 11).

A :class:`MapFamily` holds one or more base maps (a scenario's ``world2d:`` section each, one
gate) and draws ``n_maps`` variations of them, base after base in turn, from a
``numpy.random.Generator`` seeded by ``seed`` (nothing is seeded globally; :func:`draw_map`
takes the generator it uses). A variation of a base map moves its start and goal (uniformly,
each coordinate within ``shift`` m), moves its gate's two jambs together along the gap's
normal (within ``gate_shift`` m: they must stay on obstacle edges, which the map checks
decide), and draws the gate's prior (``p_passable`` and ``sigma0``, uniform within their
ranges), the camera's noise coefficient ``vision.a`` (log-uniform) and the lattice spacing
(one of ``spacing``). Every variation is built and checked as a scenario's map is
(:func:`~pacexec._model.map2d.load_map2d`, then the planner's candidate space and the start as
an origin); a variation the checks refuse is drawn again, its moves narrowed by 0.85 each time
(a narrow corridor refuses most wide moves), up to ``max_tries`` times.

Each map is solved as the corridor's scenarios are (:func:`.learn.solve_scenario`: a greedy
:class:`~pacexec._planning.plans.forest.PlanForest` from the map's start, refined until no
open node is left). The nodes are recorded **in the corridor's time unit**: dC_ub and the
improvement divided by the map's time unit (d(start, entry) / v_max) over the default
corridor's (20 s), exactly the units in which the forest queries its predictor on a map, so
that a data set learned on maps is queried in the units it was learned in. (The corridor's grid
records plain seconds, as the shipped data set always has.) sigma^2 is a width's variance
[m^2] and p(b) a probability: neither is scaled.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..._errors import ScenarioError
from ..._model.map2d import MAP_FIELDS, MapWorld, load_map2d
from ..._model.world import World
from ..settings import PlannerSettings

__all__ = [
    "REFERENCE_TIME_UNIT",
    "MapFamily",
    "MapScenario",
    "draw_map",
    "map_world_of",
]

#: The default corridor's time unit (x* - x0) / v_max [s]: the unit a map's nodes are recorded
#: in (the forest's query unit, :mod:`pacexec._planning.plans.forest`).
REFERENCE_TIME_UNIT = World().candidate_space(PlannerSettings().n_grid).time_unit
#: Each refused draw of a map narrows the next one's moves by this factor (a narrow corridor
#: refuses most wide moves; after ``max_tries`` draws the moves are nearly nil).
_SHRINK = 0.85
#: The ``world2d:`` keys a base map may hold: the map's and the world's ``detour_now``.
_SECTION_KEYS = frozenset((*MAP_FIELDS, "detour_now"))


@functools.lru_cache(maxsize=8)
def _built(section: str, spacing: float) -> MapWorld:
    fields = json.loads(section)
    detour_now = fields.pop("detour_now", True)
    built = load_map2d(fields, spacing=spacing)
    if len(built.gates) != 1:
        raise ScenarioError(
            "world2d.gates",
            f"a map to learn on has one gate; this one has {len(built.gates)}",
        )
    world = MapWorld(built, detour_now=bool(detour_now))
    space = world.candidate_space(PlannerSettings().n_grid)
    space.origin_point(world.start_point(), "world2d.start")
    return world


def map_world_of(section: Mapping[str, Any], spacing: float) -> MapWorld:
    """The world of a ``world2d:`` section (built once per section and spacing), checked as a
    map to learn on: one gate, the start an origin the planner accepts. Raises
    :class:`~pacexec._errors.ScenarioError` naming the field."""
    unknown = sorted(set(section) - _SECTION_KEYS)
    if unknown:
        raise ScenarioError(f"world2d.{unknown[0]}", "unknown field")
    return _built(json.dumps(dict(section), sort_keys=True), float(spacing))


@dataclass(frozen=True, slots=True)
class MapScenario:
    """One map of a family: its ``world2d:`` section (JSON) and lattice spacing (picklable:
    a worker process builds the map itself)."""

    section: str
    spacing: float
    base: int
    """The index of the base map it varies."""

    def build(self) -> tuple[MapWorld, tuple[float, float], float]:
        """(world, origin: the map's start, time scale: the map's time unit over the
        corridor's)."""
        world = _built(self.section, self.spacing)
        scale = world.candidate_space(PlannerSettings().n_grid).time_unit / REFERENCE_TIME_UNIT
        return world, world.start_point(), scale


@dataclass(frozen=True, slots=True)
class MapFamily:
    """Variations of base maps to learn the predictor on (see the module docstring)."""

    bases: tuple[str, ...]
    """The base maps: each a ``world2d:`` section as JSON (sorted keys)."""
    n_maps: int = 200
    seed: int = 2026
    p_passable: tuple[float, float] = (0.05, 0.95)
    sigma0: tuple[float, float] = (0.05, 0.3)
    vision_a: tuple[float, float] = (0.005, 0.02)
    """Log-uniform range of the camera's noise coefficient."""
    spacing: tuple[float, ...] = (0.5, 0.75, 1.0)
    shift: float = 1.5
    """Start and goal move within this of the base's, per coordinate [m]."""
    gate_shift: float = 0.2
    """The jambs move together along the gap's normal within this [m]."""
    n_bins: int = 8
    min_reach: float = 1e-6
    max_steps: int = 12
    nodes_per_scenario: int = 2000
    nodes_per_set: int = 3000
    max_tries: int = 50

    @classmethod
    def of(cls, sections: Sequence[Mapping[str, Any]], **fields: Any) -> MapFamily:
        """A family over ``sections`` (``world2d:`` dicts), each checked as a base map."""
        if not sections:
            raise ValueError("a map family needs at least one base map")
        for section in sections:
            map_world_of(section, PlannerSettings().spacing)
        bases = tuple(json.dumps(dict(s), sort_keys=True) for s in sections)
        return cls(bases=bases, **fields)

    def __post_init__(self) -> None:
        if self.n_maps < 1:
            raise ValueError(f"n_maps must be at least 1; got {self.n_maps}")
        if not self.spacing or min(self.spacing) <= 0.0:
            raise ValueError(f"spacing must hold positive lattice spacings; got {self.spacing}")
        for name in ("p_passable", "sigma0", "vision_a"):
            lo, hi = getattr(self, name)
            if not 0.0 < lo <= hi:
                raise ValueError(f"{name} must be a range 0 < lo <= hi; got {(lo, hi)}")
        if self.p_passable[1] >= 1.0:
            raise ValueError(f"p_passable must lie below 1; got {self.p_passable}")

    @property
    def settings(self) -> PlannerSettings:
        """The planner settings every map is solved with (its spacing is the map's own)."""
        return PlannerSettings(n_bins=self.n_bins, min_reach=self.min_reach)

    def scenarios(self) -> list[MapScenario]:
        """The family's maps, drawn in order from one generator seeded by ``seed`` (drawn
        once per family and process: each draw builds and checks its map)."""
        return list(_scenarios(self))

    def to_dict(self) -> dict[str, Any]:
        """The parameters as JSON-ready data (the data set's header): the base maps by their
        SHA-256 (of the sorted JSON) and in full, the family's ranges, the corridor's n_grid
        unset (a map's lattice replaces it) and the time unit the nodes are recorded in."""
        return {
            "world": "map2d",
            "bases": [json.loads(b) for b in self.bases],
            "bases_sha256": [hashlib.sha256(b.encode()).hexdigest() for b in self.bases],
            "n_maps": self.n_maps,
            "seed": self.seed,
            "p_passable": list(self.p_passable),
            "sigma0": list(self.sigma0),
            "vision_a": list(self.vision_a),
            "spacing": list(self.spacing),
            "shift": self.shift,
            "gate_shift": self.gate_shift,
            "n_bins": self.n_bins,
            "min_reach": self.min_reach,
            "max_steps": self.max_steps,
            "nodes_per_scenario": self.nodes_per_scenario,
            "nodes_per_set": self.nodes_per_set,
            "time_unit": REFERENCE_TIME_UNIT,
        }


@functools.lru_cache(maxsize=4)
def _scenarios(family: MapFamily) -> tuple[MapScenario, ...]:
    rng = np.random.default_rng(family.seed)
    return tuple(draw_map(family, i % len(family.bases), rng) for i in range(family.n_maps))


def draw_map(family: MapFamily, base: int, rng: np.random.Generator) -> MapScenario:
    """A checked variation of ``family.bases[base]`` drawn with ``rng`` (module docstring);
    ValueError when ``max_tries`` draws are all refused (the last refusal named)."""
    section = json.loads(family.bases[base])
    last: ScenarioError | None = None
    for attempt in range(family.max_tries):
        varied = _vary(section, family, rng, _SHRINK**attempt)
        spacing = float(rng.choice(np.asarray(family.spacing, dtype=np.float64)))
        text = json.dumps(varied, sort_keys=True)
        try:
            _built(text, spacing)
        except ScenarioError as exc:
            last = exc
            continue
        return MapScenario(text, spacing, base)
    raise ValueError(
        f"base map {base}: {family.max_tries} variations drawn, every one refused (the last: "
        f"{last}); narrow shift or gate_shift"
    )


def _vary(
    section: Mapping[str, Any], family: MapFamily, rng: np.random.Generator, shrink: float
) -> dict[str, Any]:
    out: dict[str, Any] = json.loads(json.dumps(dict(section)))
    shift = family.shift * shrink
    for key in ("start", "goal"):
        xy = np.asarray(out[key], dtype=np.float64) + rng.uniform(-shift, shift, 2)
        out[key] = [float(v) for v in xy]
    gate = dict(out["gates"][0])
    (ax, ay), (bx, by) = gate["jambs"]
    length = math.hypot(bx - ax, by - ay)
    nx, ny = (-(by - ay) / length, (bx - ax) / length) if length > 0.0 else (0.0, 0.0)
    move = float(rng.uniform(-1.0, 1.0)) * family.gate_shift * shrink
    gate["jambs"] = [[ax + move * nx, ay + move * ny], [bx + move * nx, by + move * ny]]
    gate.pop("mu0", None)
    gate["p_passable"] = float(rng.uniform(*family.p_passable))
    gate["sigma0"] = float(rng.uniform(*family.sigma0))
    out["gates"] = [gate, *out["gates"][1:]]
    vision = dict(out.get("vision", {}))
    lo, hi = family.vision_a
    vision["a"] = float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
    out["vision"] = vision
    return out
