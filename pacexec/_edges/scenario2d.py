"""A scenario's ``world2d:`` section: a 2-D map instead of the corridor (docs/model.md, §8).

The section holds the map's fields (:func:`~pacexec._model.map2d.map_spec_from_dict`) and one
of the world's: ``detour_now`` (docs/model.md, section 10; default true). The map is built once
per distinct section and lattice spacing (``planner.spacing``) and kept: building costs about
half a second, and a sweep builds the same map for every mission. The world plans for the
map's first gate (a map with several gates is refused when a mission is made: planning for
several at once is not supported yet).
"""

from __future__ import annotations

import functools
import json
from collections.abc import Mapping
from typing import Any

from .._errors import ScenarioError
from .._model.map2d import MAP_FIELDS, Map2D, MapWorld, load_map2d

__all__ = ["WORLD_FIELDS", "map_world"]

SECTION = "world2d"
#: The fields of ``world2d:`` that belong to the world rather than to the map.
WORLD_FIELDS = ("detour_now",)


@functools.lru_cache(maxsize=16)
def _built(fields: str, spacing: float) -> Map2D:
    return load_map2d(json.loads(fields), spacing=spacing)


def map_world(section: Mapping[str, Any], spacing: float) -> MapWorld:
    """The world of a ``world2d:`` section: its map, for the first gate, and ``detour_now``
    (one world per distinct section, so that its candidate tables are built once too)."""
    _refuse_unknown(section)
    detour_now = section.get("detour_now", True)
    if not isinstance(detour_now, bool):
        raise ScenarioError(f"{SECTION}.detour_now", f"expected true or false; got {detour_now!r}")
    fields = {k: v for k, v in section.items() if k not in WORLD_FIELDS}
    return _world(json.dumps(fields, sort_keys=True), spacing, detour_now)


@functools.lru_cache(maxsize=16)
def _world(fields: str, spacing: float, detour_now: bool) -> MapWorld:
    built = _built(fields, spacing)
    if len(built.gates) > 1:
        raise ScenarioError(
            f"{SECTION}.gates",
            f"a mission plans for one gate; this map has {len(built.gates)} "
            "(several gates at once are not supported yet)",
        )
    return MapWorld(built, detour_now=detour_now)


def _refuse_unknown(section: Mapping[str, Any]) -> None:
    """An unknown key of the section, named with every key the section takes."""
    known = {*MAP_FIELDS, *WORLD_FIELDS}
    for key in section:
        if key not in known:
            raise ScenarioError(
                f"{SECTION}.{key}", f"unknown field; expected one of {', '.join(sorted(known))}"
            )
