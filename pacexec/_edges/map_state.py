"""A 2-D mission at any moment, from its result: where the robot was, what it had seen, and
which report it acted on; what the map chart and the map animation draw.

The robot's path is stored as (time, point) waypoints; between two of them it followed the
world's shortest path at v_max and then stood (the simulated robot's motion, docs/model.md
section 11), so its position at time t is found by walking that polyline. The last leg of a
mission through the gate is the gate's route (the last waypoint is the goal).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .._executive import CycleRecord, MissionResult, Observation
from .._model import Belief
from .._model.belief import prob_passable
from .._model.map2d import MapWorld
from .._model.map2d.world import walk

__all__ = ["Leg", "MomentOfMission", "frame_times", "legs", "moment"]

XY = tuple[float, float]
FloatArray = NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class Leg:
    """The robot's motion between two waypoints: it left at ``start``, drove along ``line``
    at v_max and stood from its arrival until ``end``."""

    start: float
    end: float
    line: FloatArray  # (k, 2) polyline
    length: float


def legs(result: MissionResult[XY], world: MapWorld) -> list[Leg]:
    """Every leg of the mission's path, in order (none for a mission that never moved)."""
    out = []
    pairs = list(itertools.pairwise(result.path))
    for i, ((t0, a), (t1, b)) in enumerate(pairs):
        last = i == len(pairs) - 1
        target = world.destination("gate") if last and result.route == "gate" else b
        # a leg that stood still is its one point twice (no path search for it)
        line = np.asarray(world.path(a, target) if a != target else [a, b], dtype=np.float64)
        length = float(np.sum(np.hypot(*np.diff(line, axis=0).T)))
        out.append(Leg(t0, t1, line, length))
    return out


@dataclass(frozen=True, slots=True)
class MomentOfMission:
    """What a mission looked like at one time."""

    time: float
    position: XY
    travelled: FloatArray  # (k, 2): the path driven so far
    record: CycleRecord[XY] | None  # the last report read by then, if any
    looks: tuple[Observation[XY], ...]  # the looks finished by then
    p_passable: float  # P(passable) of the robot's belief then
    ended: bool


def moment(
    result: MissionResult[XY], world: MapWorld, time: float, route: Sequence[Leg]
) -> MomentOfMission:
    """The mission at ``time`` (``route`` is :func:`legs` of it)."""
    driven: list[FloatArray] = []
    position: XY = result.path[0][1] if result.path else world.start_point()
    for leg in route:
        if time <= leg.start:
            break
        done = min((time - leg.start) * world.v_max, leg.length)
        if done >= leg.length:
            driven.append(leg.line)
            position = (float(leg.line[-1, 0]), float(leg.line[-1, 1]))
            continue
        position = walk(leg.line, done)
        cut = np.cumsum(np.r_[0.0, np.hypot(*np.diff(leg.line, axis=0).T)])
        driven.append(np.vstack([leg.line[cut < done], [position]]))
        break
    travelled = np.vstack(driven) if driven else np.asarray([position], dtype=np.float64)
    records = [r for r in result.cycle_log if r.time <= time]
    looks = tuple(o for o in result.observations if o.time <= time)
    belief = Belief(looks[-1].mu, looks[-1].sigma) if looks else world.prior
    p = float(prob_passable(world, belief.mu, belief.sigma))
    end = result.path[-1][0] if result.path else result.mission_time
    return MomentOfMission(
        time=time,
        position=position,
        travelled=travelled,
        record=records[-1] if records else None,
        looks=looks,
        p_passable=p,
        ended=time >= end,
    )


def frame_times(results: Sequence[MissionResult[XY]], max_frames: int) -> list[float]:
    """A frame per report of every mission, at each look and at each mission's end (times in
    ascending order); at most ``max_frames``, evenly thinned, the first and the last kept."""
    times = {0.0}
    for result in results:
        times.update(r.time for r in result.cycle_log)
        times.update(o.time for o in result.observations)
        times.add(result.path[-1][0] if result.path else result.mission_time)
    ordered = sorted(times)
    if len(ordered) <= max_frames:
        return ordered
    keep = np.unique(np.round(np.linspace(0, len(ordered) - 1, max_frames)).astype(int))
    return [ordered[i] for i in keep]
