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
from collections.abc import AsyncIterator, Callable
from dataclasses import dataclass
from typing import ClassVar, Generic, Literal, TypeVar

import numpy as np
from numpy.typing import NDArray

from .._clock import run
from .._model.candidates import PlanningWorld
from .._model.space import Point
from .._model.world import Belief
from .incumbent import keep_incumbent
from .learning.shipped import default_predictor
from .plans.forest import Plan, PlanForest, PlanHallway
from .predictor import ImprovementPredictor
from .report import CycleReport
from .settings import PlannerSettings, Timing
from .timing import Schedule, charge

__all__ = ["AnytimeEpisode", "AnytimePlanner", "CandidateState", "Timing", "run_to_exhaustion"]

T = TypeVar("T")
FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
IntArray = NDArray[np.intp]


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
    """One planning episode of :class:`AnytimePlanner`: an async iterator of cycle reports.

    Call :meth:`robot_moved` whenever the robot has moved; :meth:`incumbent` gives FP*'s plan
    tree between cycles.
    """

    def __init__(
        self, planner: AnytimePlanner[Point], origin: Point, belief: Belief, number: int
    ) -> None:
        self._planner = planner
        self._world = planner.world
        self._space = planner.space
        self.origin: Point = self._space.origin_point(origin, "position")
        self.belief = belief
        self.number = number
        self._position: Point = self.origin
        self._forest: PlanForest[Point] | None = None
        #: Modelled charges booked back to back (a sliced episode's), else each on its own.
        self._schedule: Schedule | None = None
        self._cycle = 0
        self._done = False
        self._alive: BoolArray = np.empty(0, dtype=bool)  # not passed by the robot
        self._fss: BoolArray = np.empty(0, dtype=bool)
        self._dc: FloatArray = np.empty(0)
        self._incumbent = -1
        self._c_fp = math.inf

    # -- the protocol ----------------------------------------------------------------------

    def __aiter__(self) -> AsyncIterator[CycleReport[Point]]:
        return self

    async def __anext__(self) -> CycleReport[Point]:
        if self._done:
            raise StopAsyncIteration
        settings = self._planner.settings
        if self._forest is None:
            n_candidates = self._space.first_looks(self.origin).size
            evaluations = settings.n_bins * n_candidates
            work: Callable[[], None] = self._initial
        else:
            expand = self._fss & self._alive
            evaluations = self._forest.evaluations(expand)

            def work() -> None:
                self._refine(expand)

        charged = await self._charge(work, settings.tau * evaluations)
        report = self._finish(charged)
        self._cycle += 1
        if report.exhausted:
            self._done = True
        return report

    def robot_moved(self, position: Point) -> None:
        """The robot is now at ``position``; candidates behind it are never offered again."""
        point = self._world.as_point(position)
        if point is None:
            raise ValueError(f"position must be a point of the world; got {position!r}")
        self._position = point
        if self._forest is not None:
            self._alive &= self._space.unpassed(point, self._forest.cand_index)

    async def aclose(self) -> None:
        """Abandon the episode: iteration stops."""
        self._done = True

    # -- results between cycles --------------------------------------------------------------

    def incumbent(self) -> Plan[Point]:
        """FP*'s full plan tree and its cost (C_FP*, from the origin); after cycle 0. When FP*
        is the hallway now, its root is a :class:`~pacexec._planning.plans.tree.PlanHallway`."""
        if self._forest is None:
            raise RuntimeError("the episode has not run its first cycle yet")
        if self.fp_star_hallway:
            return Plan(
                origin=self.origin, cost=self._c_fp, root=PlanHallway(self._position, self.belief)
            )
        return self._forest.plan(self._incumbent)

    @property
    def fp_star_hallway(self) -> bool:
        """Whether FP* is the hallway now (after cycle 0)."""
        return self._is_hallway(self._incumbent)

    def _is_hallway(self, plan: int) -> bool:
        """Whether index ``plan`` of :meth:`_plan_costs` is the hallway (after cycle 0)."""
        return self._forest is not None and plan == self._forest.n_candidates

    def candidates(self) -> tuple[CandidateState[Point], ...]:
        """Every candidate of the episode (dropped ones too), ascending in x; after cycle 0."""
        forest = self._forest
        if forest is None:
            raise RuntimeError("the episode has not run its first cycle yet")
        counts = forest.open_counts()
        return tuple(
            CandidateState(
                x=self._point(c),
                c_temp=float(forest.c_temp[c]),
                dc=float(self._dc[c]) if self._fss[c] else 0.0,
                c_new=float(forest.c_temp[c] - self._dc[c]) if self._fss[c] else math.inf,
                depth=int(forest.depth[c]),
                open_nodes=int(counts[c]),
                in_fss=bool(self._fss[c]),
            )
            for c in range(forest.n_candidates)
        )

    @property
    def forest(self) -> PlanForest[Point] | None:
        """The candidates' plan trees (None before cycle 0); read it between cycles only."""
        return self._forest

    # -- the plans FP* is chosen from ------------------------------------------------------

    def _plan_costs(self) -> FloatArray:
        """C_temp of every candidate, then the hallway now [s from the origin]: the plans the
        incumbent rule chooses FP* from (index ``n_candidates`` is the hallway)."""
        forest = self._forest
        assert forest is not None
        return np.append(forest.c_temp, self._hallway_cost())

    def _live(self, candidates: BoolArray) -> BoolArray:
        """``candidates`` (a mask over the forest's candidates) and the hallway, where allowed."""
        return np.append(candidates, self._world.detour_now)

    def _hallway_cost(self) -> float:
        """The hallway from where the robot stands, from the origin; inf where not allowed."""
        world = self._world
        if not world.detour_now:
            return math.inf
        travelled = world.distance(self.origin, self._position) / world.v_max
        return travelled + self._space.hallway_time(self._position)

    def _point(self, candidate: int) -> Point:
        """Candidate ``candidate``'s first observation point."""
        assert self._forest is not None
        return self._space.point(int(self._forest.cand_index[candidate]))

    # -- the cycle -----------------------------------------------------------------------

    async def _charge(self, work: Callable[[], None], cost: float) -> float:
        """Run ``work`` and charge the clock per the planner's timing; returns the charge."""
        _, charged = await charge(self._planner.settings, work, cost, self._schedule)
        return charged

    def _initial(self) -> None:
        planner = self._planner
        # the forest refines alternatives below the root with the planner's predictor
        forest = PlanForest(
            self._world,
            self.origin,
            self.belief,
            settings=planner.settings,
            predictor=planner.predictor,
        )
        n = forest.n_candidates
        self._alive = self._space.unpassed(self._position, forest.cand_index)
        self._fss = np.ones(n, dtype=bool)
        self._incumbent = n - 1  # x*: the root's feasible plan
        self._c_fp = float(forest.c_temp[-1])
        self._dc = self._predict(forest, self._fss)
        self._forest = forest

    def _refine(self, expand: BoolArray) -> None:
        assert self._forest is not None
        self._forest.expand(expand)
        self._dc = self._predict(self._forest, expand)

    def _predict(self, forest: PlanForest[Point], chosen: BoolArray) -> FloatArray:
        # the forest backs the predictions (made with the planner's predictor) up
        # its trees, so dC also counts what revisable choices below the root may gain
        return forest.predicted_improvement(chosen)

    def _finish(self, charged: float) -> CycleReport[Point]:
        forest = self._forest
        assert forest is not None
        self._alive &= self._space.unpassed(self._position, forest.cand_index)
        alive = self._alive
        costs = self._plan_costs()
        self._incumbent = keep_incumbent(costs, self._live(alive), self._incumbent)
        self._c_fp = float(costs[self._incumbent])
        # the FSS
        c_new = forest.c_temp - self._dc
        self._fss &= alive & (c_new < self._c_fp)
        fss = np.flatnonzero(self._fss)
        exhausted = not bool(np.any(forest.open_counts()[fss] > 0))
        return self._report(
            fss,
            c_new,
            c_exp_next=self._planner.settings.tau * forest.evaluations(self._fss),
            cycle_time=charged,
            exhausted=exhausted,
        )

    def _report(
        self,
        scored: IntArray,
        c_new: FloatArray,
        *,
        c_exp_next: float,
        cycle_time: float,
        exhausted: bool,
        pending: int = 0,
        fp_star_bracketed: bool = True,
    ) -> CycleReport[Point]:
        """The report of the state now: the FSS, FP* and C_FP* as they stand; p* and min C_new
        over the ``scored`` FSS members (a sliced cycle 0 scores only the evaluated ones)."""
        forest = self._forest
        assert forest is not None
        if scored.size:
            star = int(scored[np.argmin(c_new[scored])])
            p_star: Point | None = self._point(star)
            min_c_new = float(c_new[star])
        else:
            p_star, min_c_new = None, math.inf
        members = np.flatnonzero(self._fss)
        return CycleReport(
            episode=self.number,
            cycle=self._cycle,
            origin=self.origin,
            fss=tuple(self._point(int(c)) for c in members),
            c_new=tuple(np.where(np.isin(members, scored), c_new[members], math.inf).tolist()),
            p_star=p_star,
            min_c_new=min_c_new,
            c_fp_star=self._c_fp,
            fp_star_first=(
                self._position if self.fp_star_hallway else self._point(self._incumbent)
            ),
            c_exp_next=c_exp_next,
            cycle_time=cycle_time,
            exhausted=exhausted,
            pending=pending,
            fp_star_bracketed=fp_star_bracketed,
            fp_star_hallway=self.fp_star_hallway,
        )

    def __repr__(self) -> str:
        return (
            f"AnytimeEpisode(number={self.number}, origin={self.origin}, cycle={self._cycle}, "
            f"done={self._done})"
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
