"""What the planner tells the executive after each cycle, and the planner's protocol.

This is the seam between layer 3 (planning) and layer 4 (the executive): the executive knows a
planner only through :class:`Planner` and :class:`PlanningEpisode`, so a user can bring their own.
"""

from __future__ import annotations

from collections.abc import AsyncIterator
from dataclasses import dataclass
from typing import Generic, Protocol, runtime_checkable

from .._model.space import Point
from .._model.world import Belief

__all__ = ["CycleReport", "Forecast", "ForecastingEpisode", "Planner", "PlanningEpisode"]


@dataclass(frozen=True, slots=True, kw_only=True)
class CycleReport(Generic[Point]):
    """The state of one planning episode at the end of one candidate-reducing cycle.

    Points are the world's (floats on the corridor's line). Costs are expected times in
    seconds counted from ``origin``, the robot position at which the episode began. On the
    corridor, moving forward shifts the costs of every candidate ahead by the same travel time,
    so comparisons between them do not change; subtract ``(r - origin) / v_max`` to get costs
    from a robot at ``r``.
    """

    episode: int
    """Number of the planning episode within the mission, from 1."""
    cycle: int
    """0 for the initial evaluation of the candidates, then 1, 2, ... per refinement step."""
    origin: Point
    """Robot position from which the costs below count."""
    fss: tuple[Point, ...]
    """Feasible subgoal space: first observation points with C_new < C_FP*, in the world's
    candidate order (ascending on the corridor)."""
    p_star: Point | None
    """First observation point of argmin C_new over the FSS (Eq. 2); None when the FSS is empty."""
    min_c_new: float
    """min C_new over the FSS [s]; ``inf`` when the FSS is empty."""
    c_fp_star: float
    """Cost of the incumbent FP*, the best fully specified plan so far [s]."""
    fp_star_first: Point
    """First observation point of FP*; where the robot stood at the report when FP* takes the
    hallway without looking (``fp_star_hallway``)."""
    c_exp_next: float
    """Predicted duration of the next refinement step [s]; 0 when nothing is left to expand.
    In a partial report of a sliced cycle, the rest of that cycle."""
    cycle_time: float
    """Compute time charged for this cycle [s]."""
    exhausted: bool
    """True when no open node is left to expand in any FSS candidate."""
    pending: int = 0
    """Candidates of a sliced cycle not done yet (docs/model.md, section 7): in cycle 0 those not
    evaluated (they count as in the FSS, with no C_new), in a refinement cycle those not
    refined (they keep the C_temp and C_new of the cycle before). 0 for a complete cycle
    (every report of a planner that does not slice)."""
    fp_star_bracketed: bool = True
    """Whether FP* is bracketed in a sliced cycle 0: its grid neighbours are evaluated (or
    absent), so it is a local minimum of C_temp. Always True when ``pending`` is 0."""
    fp_star_hallway: bool = False
    """FP* is the hallway now: take the hallway from where the robot stands, without looking
    (docs/model.md, section 10; only in a world that allows it). Its first step is the hallway's
    direction, so while it is FP* the strict consistency criterion holds the robot where every
    FSS point and the hallway are still on its way."""
    c_new: tuple[float, ...] = ()
    """C_new of each FSS point, in ``fss``'s order [s]; ``inf`` for a member a sliced cycle 0
    has not evaluated yet. Empty from a planner that does not say (the criteria that weigh
    candidates by it then fall back to p* alone)."""


@runtime_checkable
class PlanningEpisode(Protocol[Point]):
    """One planning episode: an async iterator of cycle reports, told when the robot moves.

    Each ``__anext__`` performs one cycle (charging its compute time to the running loop's
    clock) and returns its report; iteration stops when the episode is exhausted. ``aclose``
    abandons the episode (the executive does this when it commits).
    """

    def __aiter__(self) -> AsyncIterator[CycleReport[Point]]:
        """The iterator of reports (usually the episode itself)."""
        ...

    async def __anext__(self) -> CycleReport[Point]:
        """Run one cycle, charging its compute time to the clock; raise StopAsyncIteration
        when the episode is exhausted."""
        ...

    def robot_moved(self, position: Point) -> None:
        """The robot is now at ``position`` (on the corridor, candidates behind it are never
        offered again)."""

    async def aclose(self) -> None:
        """Abandon the episode: release what it holds. Called once, after the last cycle."""
        ...


@dataclass(frozen=True, slots=True)
class Forecast(Generic[Point]):
    """How the robot will move until the executive next says where it is: towards
    ``heading`` at ``speed`` [m/s], or standing (``heading`` None, :meth:`standing`).

    The executive gives one after each report it acts on (its motion target, at v_max); a
    planner may use it to choose which work is worth doing before the robot passes it.
    """

    heading: Point | None
    """Where the robot is driving to; None: it stands where it is."""
    speed: float = 0.0
    """Its speed on the way [m/s] (0 when standing)."""

    @classmethod
    def standing(cls) -> Forecast[Point]:
        """The robot stands where it is."""
        return cls(None, 0.0)


@runtime_checkable
class ForecastingEpisode(PlanningEpisode[Point], Protocol[Point]):
    """A :class:`PlanningEpisode` that takes the executive's :class:`Forecast` too."""

    def robot_heading(self, forecast: Forecast[Point]) -> None:
        """From the position of the last :meth:`robot_moved`, the robot moves per
        ``forecast`` (until the next :meth:`robot_moved`, which forgets it)."""


@runtime_checkable
class Planner(Protocol[Point]):
    """Makes planning episodes."""

    def episode(
        self, position: Point, belief: Belief, *, number: int = 1
    ) -> PlanningEpisode[Point]:
        """Start an episode for a robot at ``position`` holding ``belief`` about the gate."""
        ...
