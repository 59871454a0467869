"""The anytime refinement planner of docs/model.md, section 3, as an async iterator.

:class:`AnytimePlanner` makes :class:`AnytimeEpisode` objects (the
:class:`~pacexec._planning.report.Planner` and :class:`~pacexec._planning.report.PlanningEpisode`
protocols). Each ``__anext__`` runs one candidate-reducing cycle, charges its compute time to
the running loop's clock through :func:`pacexec._clock.compute`, and returns an immutable
:class:`~pacexec._planning.report.CycleReport`:

- **cycle 0** evaluates every candidate first observation point (the world's candidates the
  robot has not passed: on the corridor the grid points at or ahead of it; on a map all):
  C_temp, the incumbent FP*, dC, C_new and the FSS. It costs K evaluations per candidate.
- **cycle n >= 1** is one refinement step: every expandable open node of every FSS candidate is
  expanded, then C_temp, FP*, dC, C_new and the FSS are recomputed. It costs
  K x (x's next points + 1) evaluations per expanded node at x (on the corridor the grid in
  [x, x*], a look again in place included; on a map every candidate),
  over the plan's open nodes and those of its live alternatives.

The report with ``exhausted=True`` (no open node left in any FSS candidate, in particular an
empty FSS) is the last one: the next ``__anext__`` raises :class:`StopAsyncIteration`.

An episode is one :class:`~pacexec._planning.episode.EpisodeState` and the schedules that
drive it (:mod:`pacexec._planning.episode`): here whole cycles
(:class:`~pacexec._planning.episode.WholeCycles`); :class:`~pacexec.SlicedPlanner`'s episodes
run the same state by other schedules. The executive tells an episode where the robot is
(:meth:`AnytimeEpisode.robot_moved`) and how it will move on
(:meth:`AnytimeEpisode.robot_heading`, a :class:`~pacexec._planning.report.Forecast`).

Choices made where docs/model.md leaves room:

- Costs count from the episode's origin, the robot position given to
  :meth:`AnytimePlanner.episode`; :meth:`AnytimeEpisode.robot_moved` changes no cost.
- FP* is the candidate with the lowest C_temp (with its open nodes assigned F every candidate
  is a fully specified plan, and C_temp never rises, so this is the best plan found so far);
  it starts as the root's feasible plan (x*) and changes only to a strictly cheaper candidate.
  Should the robot pass FP*'s first point (the executive never lets it), FP* is re-chosen
  among the candidates still ahead.
- **The hallway now** (docs/model.md, section 10; when ``World.detour_now``) is one more fully
  specified plan beside the candidates: no look, cost detour(r) from where the robot stands,
  counted from the origin like every cost ((r - origin) / v_max + detour(r)). It competes for
  FP* by the same rule (it comes after every candidate, so a tie keeps the look); it is never in
  the FSS (its C_new is its cost, never below C_FP*). Its cost from the origin rises as the
  robot drives ahead, so once a cheaper candidate has beaten it, it does not come back unless
  the robot turns round. Every state of every plan tree may take it too (:mod:`.plans.forest`).
- The FSS only ever shrinks: a candidate leaves it when C_new >= C_FP* or when the robot has
  passed its point (further than 1e-9 m), and never returns within the episode.
- p* and the report's other argmins break ties towards the smaller x.
- ``timing``: "modelled" charges tau x evaluations (deterministic); "measured" charges
  ``factor`` x the CPU time the cycle really used; "none" charges nothing (an oracle). In every
  mode ``c_exp_next`` is the modelled prediction tau x evaluations of the next step, and
  ``cycle_time`` is what the cycle charged.
- dC of a candidate is
  :meth:`~pacexec._planning.plans.forest.PlanForest.predicted_improvement`: over its plan's open
  nodes, reach x clip(prediction, 0, dC_ub), plus the predicted gains of the
  live alternatives below the root.
"""

from __future__ import annotations

import math
from collections.abc import AsyncIterator
from dataclasses import dataclass
from typing import ClassVar, Generic, Literal

from .._clock import run
from .._model.candidates import PlanningWorld
from .._model.space import Point
from .._model.world import Belief
from .episode import CycleSchedule, EpisodeState, WholeCycles
from .learning.shipped import default_predictor
from .plans.forest import Plan, PlanForest
from .predictor import ImprovementPredictor
from .report import CycleReport, Forecast
from .settings import PlannerSettings, Timing

__all__ = ["AnytimeEpisode", "AnytimePlanner", "CandidateState", "Timing", "run_to_exhaustion"]


@dataclass(frozen=True, slots=True, kw_only=True)
class CandidateState(Generic[Point]):
    """One candidate of an episode at the end of the last cycle (for inspection and tests)."""

    x: Point
    """First observation point (a line coordinate [m] on the corridor)."""
    c_temp: float
    """C_temp [s from the origin]."""
    dc: float
    """Predicted improvement (0 outside the FSS)."""
    c_new: float
    """C_temp - dC (``inf`` outside the FSS)."""
    depth: int
    """Refinement steps applied to this candidate."""
    open_nodes: int
    """Expandable open nodes left."""
    in_fss: bool
    """Whether the candidate is in the FSS."""


class AnytimePlanner(Generic[Point]):
    """The anytime refinement planner (docs/model.md, section 3).

    ``predictor`` defaults to the shipped learned one (:func:`~pacexec._planning.predictor.
    default_predictor`); ``settings`` (:class:`~pacexec.PlannerSettings`, docs/model.md's
    defaults if None) give the grid, the bins K, tau and how cycles are charged (see the module
    docstring); open nodes reached with probability below ``settings.min_reach`` are closed.
    """

    reports_slices: ClassVar[bool] = False
    """Its reports are whole cycles (:class:`~pacexec.SlicedPlanner`'s may be slices)."""

    def __init__(
        self,
        world: PlanningWorld[Point],
        predictor: ImprovementPredictor | None = None,
        *,
        settings: PlannerSettings | None = None,
    ) -> None:
        settings = PlannerSettings() if settings is None else settings
        #: The world's candidates (building them checks that the settings fit the world).
        self.space = world.candidate_space(settings.n_grid)
        self.world = world
        self.settings = settings
        self.predictor: ImprovementPredictor = (
            default_predictor() if predictor is None else predictor
        )

    @property
    def timing(self) -> Timing:
        return self.settings.timing

    def episode(self, position: Point, belief: Belief, *, number: int = 1) -> AnytimeEpisode[Point]:
        """Start an episode for a robot at ``position`` holding ``belief`` about the gate."""
        return AnytimeEpisode(self, position, belief, number)

    def __repr__(self) -> str:
        return (
            f"AnytimePlanner(settings={self.settings!r}, predictor={type(self.predictor).__name__})"
        )


class AnytimeEpisode(Generic[Point]):
    """One planning episode: an async iterator of cycle reports.

    It is one :class:`~pacexec._planning.episode.EpisodeState` driven by schedules
    (:mod:`pacexec._planning.episode`): ``first`` runs cycle 0, ``refine`` the cycles after
    (both :class:`~pacexec._planning.episode.WholeCycles` for :class:`AnytimePlanner`);
    ``booked`` books modelled charges back to back, ``keep_plans`` keeps FP*'s plan tree at
    each report (:attr:`fp_star_plan`). Call
    :meth:`robot_moved` whenever the robot has moved (and :meth:`robot_heading` with the
    executive's forecast); :meth:`incumbent` gives FP*'s plan tree between cycles.
    """

    def __init__(
        self,
        planner: AnytimePlanner[Point],
        origin: Point,
        belief: Belief,
        number: int,
        *,
        first: CycleSchedule[Point] | None = None,
        refine: CycleSchedule[Point] | None = None,
        booked: bool = False,
        keep_plans: bool = False,
    ) -> None:
        self.state: EpisodeState[Point] = EpisodeState(
            planner.world,
            planner.space,
            planner.settings,
            planner.predictor,
            origin=origin,
            belief=belief,
            number=number,
            booked=booked,
        )
        """The episode's state (read it between cycles only)."""
        whole: WholeCycles[Point] = WholeCycles()
        self.first: CycleSchedule[Point] = whole if first is None else first
        """The schedule of cycle 0."""
        self.refine: CycleSchedule[Point] = whole if refine is None else refine
        """The schedule of cycles 1, 2, ..."""
        self._fp_plan: Plan[Point] | None = None
        self._keep_plans = keep_plans

    @property
    def origin(self) -> Point:
        """The robot position the episode began at (costs count from it)."""
        return self.state.origin

    @property
    def belief(self) -> Belief:
        """The belief about the gate the episode plans from."""
        return self.state.belief

    @property
    def number(self) -> int:
        """The episode's number within the mission, from 1."""
        return self.state.number

    # -- the protocol ----------------------------------------------------------------------

    def __aiter__(self) -> AsyncIterator[CycleReport[Point]]:
        return self

    async def __anext__(self) -> CycleReport[Point]:
        state = self.state
        if state.done:
            raise StopAsyncIteration
        schedule = self.first if state.cycle == 0 else self.refine
        report = await schedule.step(state)
        if self._keep_plans:
            self._fp_plan = state.incumbent()
        return report

    def robot_moved(self, position: Point) -> None:
        """The robot is now at ``position``; candidates behind it are never offered again.
        Forgets the last :meth:`robot_heading` (until told again the planner assumes the
        robot drives on at v_max)."""
        point = self.state.world.as_point(position)
        if point is None:
            raise ValueError(f"position must be a point of the world; got {position!r}")
        self.state.moved(point, None)

    def robot_heading(self, forecast: Forecast[Point]) -> None:
        """From the position of the last :meth:`robot_moved`, the robot moves per
        ``forecast`` (:class:`~pacexec._planning.report.Forecast`)."""
        heading = forecast.heading
        point = None if heading is None else self.state.world.as_point(heading)
        if heading is not None and point is None:
            raise ValueError(
                f"the forecast's heading must be a point of the world; got {heading!r}"
            )
        if not (forecast.speed >= 0.0 and math.isfinite(forecast.speed)):
            raise ValueError(f"the forecast's speed must be finite and >= 0; got {forecast.speed}")
        self.state.moved(self.state.position, Forecast(point, forecast.speed))

    async def aclose(self) -> None:
        """Abandon the episode: iteration stops."""
        self.state.done = True

    # -- results between cycles --------------------------------------------------------------

    def incumbent(self) -> Plan[Point]:
        """FP*'s full plan tree and its cost (C_FP*, from the origin); after cycle 0. When FP*
        is the hallway now, its root is a :class:`~pacexec._planning.plans.tree.PlanHallway`."""
        return self.state.incumbent()

    @property
    def fp_star_plan(self) -> Plan[Point] | None:
        """FP*'s plan tree as of the last report (None before it, and in an episode made
        without ``keep_plans``: a sliced planner's keeps them, for its preparations).

        Taken when the report is made: between reports the forest may already hold the next
        cycle's work (on the virtual clock a cycle's work runs when it starts, and is revealed
        when its time is charged), which a preparation must not see.
        """
        return self._fp_plan

    @property
    def fp_star_hallway(self) -> bool:
        """Whether FP* is the hallway now (after cycle 0)."""
        return self.state.is_hallway(self.state.fp_star)

    def candidates(self) -> tuple[CandidateState[Point], ...]:
        """Every candidate of the episode (dropped ones too), ascending in x; after cycle 0."""
        state = self.state
        forest = state.the_forest()
        counts = forest.open_counts()
        fss, dc = state.fss, state.dc
        return tuple(
            CandidateState(
                x=state.point(c),
                c_temp=float(forest.c_temp[c]),
                dc=float(dc[c]) if fss[c] else 0.0,
                c_new=float(forest.c_temp[c] - dc[c]) if fss[c] else math.inf,
                depth=int(forest.depth[c]),
                open_nodes=int(counts[c]),
                in_fss=bool(fss[c]),
            )
            for c in range(forest.n_candidates)
        )

    @property
    def forest(self) -> PlanForest[Point] | None:
        """The candidates' plan trees (None before cycle 0); read it between cycles only."""
        return self.state.forest

    def __repr__(self) -> str:
        state = self.state
        return (
            f"{type(self).__name__}(number={state.number}, origin={state.origin}, "
            f"cycle={state.cycle}, done={state.done})"
        )


def run_to_exhaustion(
    planner: AnytimePlanner[Point],
    position: Point,
    belief: Belief,
    *,
    clock: Literal["virtual", "wall"] = "virtual",
) -> tuple[list[CycleReport[Point]], AnytimeEpisode[Point]]:
    """Run one episode's cycles until exhausted (no commitment, the robot standing still)."""

    async def main() -> tuple[list[CycleReport[Point]], AnytimeEpisode[Point]]:
        ep = planner.episode(position, belief)
        return [r async for r in ep], ep

    return run(main(), clock=clock)
