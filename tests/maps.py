"""The shipped 2-D maps (scenarios/maps/), each built once per test session."""

from __future__ import annotations

import functools
from pathlib import Path

import yaml

from pacexec._model.map2d import Map2D, MapWorld, load_map2d

MAPS = Path(__file__).resolve().parents[1] / "scenarios" / "maps"


@functools.cache
def shipped_map(name: str) -> Map2D:
    """``scenarios/maps/{name}.yaml``, built."""
    data = yaml.safe_load((MAPS / f"{name}.yaml").read_text("utf-8"))
    return load_map2d(data["world2d"])


@functools.cache
def shipped_world(name: str) -> MapWorld:
    """The executive's world on the shipped map ``name``, for its first gate."""
    return MapWorld(shipped_map(name))


def candidate_points(world: MapWorld) -> list[tuple[float, float]]:
    """The map's candidate observation points as pairs, in the map's order."""
    return [(float(x), float(y)) for x, y in world.map2d.candidates]
