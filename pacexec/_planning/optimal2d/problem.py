"""One gate's decision problem, read once from a :class:`~pacexec._model.map2d.Map2D`.

The dynamic programme needs, for every candidate observation of the gate: where it is, its
noise, the travel time to every other one, and what passing or taking the hallway costs from
there. Everything comes from the map's public methods (its key-point table, ``pass_cost``,
``detour_cost``); nothing here computes geometry.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..._model.map2d import GateRef, Map2D

__all__ = ["GateProblem"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]


@dataclass(frozen=True, eq=False)
class GateProblem:
    """The looks at one gate and the costs around them (seconds), for the one-gate DP.

    Look ``m`` is the map's observation (candidate ``candidate[m]``, this gate); after it the
    robot stands at ``points[m]``. ``travel[l, m]`` is d(points[l], points[m]) / v_max with
    every gate closed; ``pass_cost[m]`` is section 8's pass cost through this gate,
    ``detour[m]`` the hallway, both from ``points[m]``.
    """

    map: Map2D
    gate: int
    points: FloatArray
    candidate: IntArray
    noise: FloatArray
    travel: FloatArray
    pass_cost: FloatArray
    detour: FloatArray
    to_entry: FloatArray
    """d(points[m], e) / v_max: where a robot that wrongly believed "passable" finds out."""
    entry_detour: float
    """The hallway from the gate's entry: what that robot pays then (section 8)."""

    @classmethod
    def from_map(cls, world: Map2D, gate: GateRef = 0) -> GateProblem:
        """The problem of ``gate`` on a one-gate map (ValueError on a map of several gates:
        their exact optimum is not computed, see :func:`~.clairvoyant.clairvoyant_bound`)."""
        if len(world.gates) != 1:
            names = ", ".join(g.name for g in world.gates)
            raise ValueError(
                f"the exact 2-D optimum is computed for a map of one gate; this map has "
                f"{len(world.gates)} ({names}): use clairvoyant_bound for a lower bound"
            )
        j = world.gate_index(gate)
        obs = world.observations
        mine = obs.gate == j
        candidate = np.asarray(obs.point[mine], dtype=np.intp)
        if candidate.size == 0:
            raise ValueError(f"no candidate sees gate {world.gates[j].name!r}")
        points = np.asarray(world.candidates[candidate], dtype=np.float64)
        v = world.spec.v_max
        # Candidates are key points: their distances are rows of the build-time table.
        travel = world.table[np.ix_(candidate, candidate)] / v
        entry_row = int(world.entry_indices[j])
        entry = world.points[entry_row]
        return cls(
            map=world,
            gate=j,
            points=points,
            candidate=candidate,
            noise=np.asarray(obs.noise[mine], dtype=np.float64),
            travel=np.asarray(travel, dtype=np.float64),
            pass_cost=np.asarray(world.pass_cost(points, j), dtype=np.float64),
            detour=np.asarray(world.detour_cost(points), dtype=np.float64),
            to_entry=np.asarray(world.table[candidate, entry_row] / v, dtype=np.float64),
            entry_detour=float(world.detour_cost(entry)[0]),
        )

    # -- the numbers of the world the rule of classification needs ---------------------------

    @property
    def robot_width(self) -> float:
        """W [m]: the robot passes iff the gate's width exceeds it."""
        return float(self.map.spec.robot_width)

    @property
    def k(self) -> float:
        """The classification's confidence multiplier."""
        return float(self.map.spec.k)

    @property
    def t_obs(self) -> float:
        """The time of one look [s]."""
        return float(self.map.spec.t_obs)

    @property
    def n_looks(self) -> int:
        """How many candidate observations of the gate."""
        return int(self.points.shape[0])

    def travel_from(self, position: ArrayLike) -> FloatArray:
        """(L,) seconds from ``position`` (any point of free space) to every look point."""
        seconds = self.map.distances(position, self.points)[0] / self.map.spec.v_max
        return np.asarray(seconds, dtype=np.float64)

    def hallway_from(self, position: ArrayLike) -> float:
        """The hallway from ``position`` [s] (section 9: the gate treated as closed)."""
        return float(self.map.detour_cost(position)[0])
