"""What the plan forest knows of a world: its candidate observation points, as tables.

The plan trees of docs/model.md, section 2, are the same in every world: a node is the unknown
outcome of a look at one candidate point, its bin states choose the next look among that
point's next points, and every cost is a sum of travel, look, pass and detour terms. What
differs between worlds is only *which* points there are, how far apart they lie and what the
routes from them cost. A world hands the forest those numbers once, as a
:class:`CandidateSpace`: flat arrays over the candidates (the exact point last) and, for each
candidate, the list of next points a node there may look at (compressed rows: ``action`` from
``action_start[i]`` to ``action_start[i + 1]``, nearest first, so that a tie between two next
points keeps the nearer one).

The corridor fills it from its grid (:class:`~.world.CorridorSpace`); a map from its lattice
and distance tables. Distances are metres along the robot's shortest paths, costs seconds.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Generic, Protocol

import numpy as np
from numpy.typing import NDArray
from typing_extensions import TypeVar

from .space import Point, WorldModel

__all__ = ["TOLERANCE", "CandidateSpace", "CandidateTables", "PlanningWorld"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

#: Distances [m] closer than this are one (the corridor's and a map's position tolerance).
TOLERANCE = 1e-9


@dataclass(frozen=True, slots=True, eq=False)
class CandidateTables:
    """The candidate observation points of one world, the exact point last (index n - 1).

    Every array is made read-only when the tables are made (a space may be shared by every
    episode of a world).
    """

    points: FloatArray
    """(n,) line coordinates or (n, 2) map points."""
    noise: FloatArray
    """(n,) s of one look from each point [m]; 0 at the exact point."""
    pass_: FloatArray
    """(n,) the time from each point through the gate to the destination [s]."""
    detour: FloatArray
    """(n,) the time from each point by the hallway to the destination [s]."""
    to_exact: FloatArray
    """(n,) the distance from each point to the exact point [m]."""
    action_start: IntArray
    """(n + 1,) where each point's next points begin in :attr:`action` (compressed rows)."""
    action: IntArray
    """The noisy next points (indices < n - 1) of a node at each point, nearest first; the
    point itself among them is a look again in place."""
    action_distance: FloatArray
    """The distance from the node's point to each next point [m], aligned with :attr:`action`."""
    action_pass: FloatArray
    """The time of a node's point to the destination through the gate when the look at the
    next point says passable: d(x, x')/v_max + pass(x') [s], aligned with :attr:`action`.
    (The corridor's is pass(x): on a line the travel folds into the pass term.)"""

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            getattr(self, field.name).setflags(write=False)

    @property
    def n(self) -> int:
        """The number of candidates, the exact point included."""
        return int(self.noise.size)

    @property
    def action_count(self) -> IntArray:
        """(n,) how many noisy next points a node at each point has."""
        counts: IntArray = np.diff(self.action_start)
        return counts


#: A space's point type where it is also given back.
PointOut = TypeVar("PointOut", default=float)


class CandidateSpace(Protocol, Generic[PointOut]):
    """A world's candidates for the plan forest (see the module docstring)."""

    @property
    def tables(self) -> CandidateTables:
        """The candidates' tables."""
        ...

    @property
    def time_unit(self) -> float:
        """The world's time scale [s] (the drive from the start to the exact point), in which
        a learned predictor's answers are scaled from the worlds it learned on."""
        ...

    def point(self, index: int) -> PointOut:
        """Candidate ``index`` as a point of the world."""
        ...

    def first_looks(self, origin: PointOut) -> IntArray:
        """The candidates an episode that begins at ``origin`` may look at first (the points
        it has not passed), ascending, the exact point (n - 1) last."""
        ...

    def distances_from(self, origin: PointOut, indices: IntArray) -> FloatArray:
        """The distance from ``origin`` to each candidate of ``indices`` [m] (on the corridor
        signed: negative for a point behind ``origin``)."""
        ...

    def unpassed(self, position: PointOut, indices: IntArray) -> NDArray[np.bool_]:
        """Which candidates of ``indices`` a robot at ``position`` has not passed (on a map,
        where "behind" has no meaning, every one)."""
        ...

    def unpassed_after(
        self, position: PointOut, indices: IntArray, heading: PointOut | None, drive: float
    ) -> NDArray[np.bool_]:
        """Which candidates of ``indices`` a robot at ``position`` would still not have passed
        after driving ``drive`` metres on towards ``heading`` (None: standing); on a map,
        every one."""
        ...

    def neighbours(self, index: int) -> IntArray:
        """The candidates next to candidate ``index`` (its grid or lattice neighbours),
        ascending: where a sliced cycle looks to confirm that a candidate is a local minimum."""
        ...

    def hallway_time(self, position: PointOut) -> float:
        """The time from ``position`` by the hallway to the destination [s]."""
        ...

    def exact_distance_from(self, origin: PointOut) -> float:
        """The distance from ``origin`` to the exact point [m]."""
        ...

    def origin_point(self, origin: object, name: str) -> PointOut:
        """``origin`` as a point of the world where an episode may begin; ValueError, naming
        ``name``, where it may not."""
        ...


class PlanningWorld(WorldModel[Point], Protocol[Point]):
    """A world the planner can plan in: the executive's :class:`~.space.WorldModel`, its
    candidates, and whether a plan may take the hallway without looking."""

    @property
    def detour_now(self) -> bool:
        """A plan may take the hallway where it stands (docs/model.md, section 10)."""
        ...

    def candidate_space(self, count: int) -> CandidateSpace[Point]:
        """The world's candidates; ``count`` is the planner's resolution (the corridor's grid
        size; a map's lattice is part of the map and its answer does not depend on it)."""
        ...
