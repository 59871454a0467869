"""What a mission leaves behind: its observations, the cycles as read, and the result."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Generic, Literal

from .._model.classification import Classification
from .._model.space import Point, Route
from .dithering import path_ratio

__all__ = [
    "NOT_TRACED",
    "CycleRecord",
    "MissionResult",
    "Observation",
    "Outcome",
    "Route",
    "RouteReason",
]

Outcome = Literal["normal", "cancelled", "fault", "error"]
RouteReason = Literal["passable", "impassable", "blocked", "hallway-now"]
"""Why the robot took its route: the look's classification (``passable``, ``impassable``), the
gate found too narrow on arrival (``blocked``), or the hallway taken without a look that
decided it (``hallway-now``, docs/model.md section 10)."""
"""How a mission ended: ``normal``; ``fault``: the world failed it (a robot call, an
observation, the planner, no decision), and :meth:`~pacexec.Executive.run` returns the result;
``error``: code raised (a criterion of the strategy, or pacexec itself), and ``run`` raises
that exception after stopping the robot; ``cancelled``: the task was cancelled, and ``run``
raises :class:`asyncio.CancelledError`. The trace's ``end`` and ``partial()`` say the same."""


@dataclass(frozen=True, slots=True, kw_only=True)
class Observation(Generic[Point]):
    """One observation of the gate and what the robot concluded from it."""

    position: Point
    time: float
    """Mission time at which the observation ended [s]."""
    measurement: float
    classification: Classification
    mu: float
    """Posterior mean of the gate width after the observation [m]."""
    sigma: float
    """Posterior standard deviation after the observation [m]."""

    def as_dict(self) -> dict[str, Any]:
        return {
            "position": self.position,
            "time": self.time,
            "measurement": self.measurement,
            "classification": self.classification,
            "mu": self.mu,
            "sigma": self.sigma,
        }


@dataclass(frozen=True, slots=True, kw_only=True)
class CycleRecord(Generic[Point]):
    """One planner report as the executive read it (for charts such as Fig. 11)."""

    episode: int
    cycle: int
    time: float
    position: Point
    fss: tuple[Point, ...]
    p_star: Point | None
    target: Point | None
    case: str


@dataclass(frozen=True, slots=True, kw_only=True)
class MissionResult(Generic[Point]):
    """What happened in one mission. Times are mission times [s], distances metres; points
    are the world's (line coordinates on the corridor)."""

    strategy: str
    clock: Literal["virtual", "wall"]
    consistency: str | None = None
    """The strategy's consistency criterion by name (``strict``, ``expected-gain``, ...:
    :data:`~pacexec.CONSISTENCY_NAMES`); None for a strategy that heads elsewhere by design
    (``sequential``, ``naive``, ``goodwin``) or a criterion of the user's own."""
    seed: int | None
    true_width: float | None
    outcome: Outcome
    """``normal``, ``fault`` (returned), ``error`` or ``cancelled`` (raised): see
    :data:`Outcome`; ``cause`` says why."""
    cause: str | None
    mission_time: float
    planning_time: float
    idle_time: float
    """Time the robot stood still while a planning episode ran."""
    motion_time: float
    observation_time: float
    waiting_time: float = 0.0
    """Time the robot stood neither planning nor observing (robot calls answering late, stops,
    retries): ``mission_time = motion_time + observation_time + idle_time + waiting_time``."""
    distance: float
    position: Point
    """Where the robot was at the end (the destination when normal)."""
    cycles: int
    episodes: int
    observations: tuple[Observation[Point], ...]
    route: Route | None
    """``gate`` or ``detour``; None if the mission did not get that far."""
    route_reason: RouteReason | None = None
    """Why the robot took ``route`` (:data:`RouteReason`): ``hallway-now`` when it took the
    hallway without looking; None if the mission did not get that far."""
    heading_reversals: int = 0
    """Turns of more than 90 degrees on the way to the last look (the search path; the whole
    path with no look): a measure of dithering (:mod:`pacexec._executive.dithering`)."""
    search_path: float = 0.0
    """The length of that search path [m]."""
    search_shortest: float = math.nan
    """The shortest path from the start to where the robot finally looked [m]; ``nan`` when
    it never looked. ``search_path / search_shortest`` (:attr:`search_path_ratio`) is the other
    measure of dithering."""
    path: tuple[tuple[float, Point], ...] = field(repr=False)
    """(time, position) waypoints of the robot; shortest paths between them."""
    cycle_log: tuple[CycleRecord[Point], ...] = field(repr=False)

    @property
    def search_path_ratio(self) -> float:
        """The search path over the shortest path to the last look: 1 when the robot drove no
        farther than it had to; ``nan`` with no look (:mod:`pacexec._executive.dithering`)."""
        return path_ratio(self.search_path, self.search_shortest)

    def summary(self) -> dict[str, Any]:
        """A JSON-ready summary (everything but the path and the cycle log)."""
        return {
            "strategy": self.strategy,
            "consistency": self.consistency,
            "clock": self.clock,
            "seed": self.seed,
            "true_width": self.true_width,
            "outcome": self.outcome,
            "cause": self.cause,
            "mission_time": self.mission_time,
            "planning_time": self.planning_time,
            "idle_time": self.idle_time,
            "motion_time": self.motion_time,
            "observation_time": self.observation_time,
            "waiting_time": self.waiting_time,
            "distance": self.distance,
            "position": self.position,
            "cycles": self.cycles,
            "episodes": self.episodes,
            "observations": [o.as_dict() for o in self.observations],
            "route": self.route,
            "route_reason": self.route_reason,
            "heading_reversals": self.heading_reversals,
            "search_path": self.search_path,
            "search_shortest": _number(self.search_shortest),
            "search_path_ratio": _number(self.search_path_ratio),
        }


NOT_TRACED = frozenset(
    {"observations", "heading_reversals", "search_path", "search_shortest", "search_path_ratio"}
)
"""The summary's keys the trace's ``end`` event leaves out: the observations have their own
events, and the measures of dithering are read off the path the ``move`` events give."""


def _number(value: float) -> float | None:
    """A float for JSON: None for nan and inf (JSON has neither)."""
    return value if math.isfinite(value) else None
