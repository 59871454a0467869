"""One planning episode's state, and the schedules that drive it (docs/model.md, section 3).

An episode is one :class:`EpisodeState` and the **schedules** that run its steps: each step
does some work on the state (build the forest, expand some candidates), charges it to the
clock through :meth:`EpisodeState.charge` (the one place an episode charges time) and ends
with a report from the state. A schedule knows the state only through the surface below:

- what it holds, read-only between steps: ``forest``, ``alive`` (the candidates the robot has
  not passed), ``fss``, ``dc``, ``fp_star`` (FP*'s index among :meth:`~EpisodeState.plan_costs`,
  the hallway last), ``c_fp_star``, ``cycle``, ``done``, ``position`` and ``forecast``;
- what a step may do: :meth:`~EpisodeState.start` (cycle 0's forest, every candidate in the
  FSS, x* as FP*), :meth:`~EpisodeState.expand`, :meth:`~EpisodeState.set_dc`,
  :meth:`~EpisodeState.drop_passed`, :meth:`~EpisodeState.charge`;
- the incumbent rule, once for every schedule: :meth:`~EpisodeState.best_plan`
  (:func:`~pacexec._planning.incumbent.keep_incumbent` over the plans a step knows);
- how a step ends: :meth:`~EpisodeState.end_cycle` (the end of a whole cycle, written once:
  FP* by the rule, the FSS test, the report; the cycle counts on) or
  :meth:`~EpisodeState.mid_report` (a report in the middle of a sliced cycle).

:class:`WholeCycles` is the plain planner's schedule: cycle 0 evaluates every candidate,
each later cycle expands every open node of the FSS. Before cycle 0 every schedule asks
:meth:`EpisodeState.hallway_proven` (the clairvoyant bound of :func:`hallway_proven`); where it
holds, :class:`WholeCycles`' first step is the episode's one report: the hallway, nothing to
refine. The sliced first cycle
(:class:`~pacexec._planning.hiding.slicing.SlicedFirstCycle`) and sliced refinement cycles
(:class:`~pacexec._planning.hiding.refining.SlicedRefinement`) are schedules over the same
state; the episode (:class:`~pacexec._planning.planner.AnytimeEpisode`) asks its schedules
for one step at each ``__anext__``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Generic, Protocol

import numpy as np
from numpy.typing import NDArray

from .._model.belief import prob_passable
from .._model.candidates import CandidateSpace, PlanningWorld
from .._model.space import Point
from .._model.world import Belief
from .incumbent import keep_incumbent
from .plans.forest import Plan, PlanForest, PlanHallway
from .predictor import ImprovementPredictor
from .report import CycleReport, Forecast
from .settings import PlannerSettings
from .timing import Schedule, charge

__all__ = ["CycleSchedule", "EpisodeState", "WholeCycles", "hallway_proven"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
IntArray = NDArray[np.intp]


def hallway_proven(
    world: PlanningWorld[Point], space: CandidateSpace[Point], origin: Point, belief: Belief
) -> bool:
    """Whether the hallway now from ``origin`` beats every plan that looks first, proven by
    a bound before anything is evaluated (docs/model.md, section 10).

    A plan whose first look is at x costs at least the drive there, one observation and then
    the gate's truth known at no cost: d(origin, x) / v_max + t_obs + p pass(x) + (1 - p)
    detour(x) (any policy after the look costs, given the truth, at least the best route
    from x for that truth, and the truth is passable with probability p). At x* that bound
    is x*'s feasible plan itself. When the hallway is strictly cheaper than the least bound
    (a tie keeps a look, as the incumbent rule does), no plan that looks can beat it.
    """
    if not world.detour_now:
        return False
    t = space.tables
    first = space.first_looks(origin)
    p = float(prob_passable(world, belief.mu, belief.sigma))
    bound = (
        space.distances_from(origin, first) / world.v_max
        + world.t_obs
        + p * t.pass_[first]
        + (1.0 - p) * t.detour[first]
    )
    return bool(space.hallway_time(origin) < float(np.min(bound)))


def bound_evaluations(settings: PlannerSettings, candidates: int) -> int:
    """Evaluations charged for the bound of :func:`hallway_proven` over ``candidates``: a few
    multiply-adds a candidate against the ~2K + 2 normal CDFs of one (bin x action)
    evaluation."""
    return math.ceil(candidates / (2 * settings.n_bins + 2))


class EpisodeState(Generic[Point]):
    """The state of one planning episode, driven by schedules (see the module docstring).

    Costs count from ``origin``. ``booked`` keeps modelled charges back to back
    (:class:`~pacexec._planning.timing.Schedule`: a sliced episode's many short steps), else
    each step is charged on its own.
    """

    def __init__(
        self,
        world: PlanningWorld[Point],
        space: CandidateSpace[Point],
        settings: PlannerSettings,
        predictor: ImprovementPredictor,
        *,
        origin: Point,
        belief: Belief,
        number: int = 1,
        booked: bool = False,
    ) -> None:
        self.world = world
        self.space = space
        self.settings = settings
        self.predictor = predictor
        self.origin: Point = space.origin_point(origin, "position")
        self.belief = belief
        self.number = number
        self.position: Point = self.origin
        """Where the robot was last told to be."""
        self.forecast: Forecast[Point] | None = None
        """How the robot moves on from :attr:`position` (None: not told; see
        :meth:`travel`)."""
        self.forest: PlanForest[Point] | None = None
        """The candidates' plan trees (None before cycle 0's first step)."""
        self.cycle = 0
        """The cycle the next step belongs to."""
        self.done = False
        """No step is left (exhausted or abandoned)."""
        self.alive: BoolArray = np.empty(0, dtype=bool)
        self.fss: BoolArray = np.empty(0, dtype=bool)
        self.dc: FloatArray = np.empty(0)
        self.fp_star = -1
        self.c_fp_star = math.inf
        self._booking = Schedule() if booked else None

    # -- what a step may do ----------------------------------------------------------------

    async def charge(self, work: Callable[[], None], cost: float) -> float:
        """Run ``work`` and charge the clock per the settings' timing (``cost``: the modelled
        charge, tau x evaluations); returns the charge. Every step of every schedule charges
        here."""
        _, charged = await charge(self.settings, work, cost, self._booking)
        return charged

    def start(self) -> PlanForest[Point]:
        """Cycle 0's forest (every candidate evaluated): each in the FSS, x* FP*, dC of all."""
        forest = PlanForest(
            self.world,
            self.origin,
            self.belief,
            settings=self.settings,
            predictor=self.predictor,
        )
        n = forest.n_candidates
        self.alive = self.space.unpassed(self.position, forest.cand_index)
        self.fss = np.ones(n, dtype=bool)
        self.fp_star = n - 1  # x*: the root's feasible plan
        self.c_fp_star = float(forest.c_temp[-1])
        # the forest backs the predictions (made with the planner's predictor) up
        # its trees, so dC also counts what revisable choices below the root may gain
        self.dc = forest.predicted_improvement(self.fss)
        self.forest = forest
        return forest

    def expand(self, chosen: BoolArray) -> None:
        """Expand the open nodes of the ``chosen`` candidates (dC is for :meth:`set_dc`)."""
        self.the_forest().expand(chosen)

    def set_dc(self, chosen: BoolArray, *, only: int | None = None) -> None:
        """dC of the ``chosen`` candidates, predicted anew (of candidate ``only`` alone, the
        rest kept, when given)."""
        dc = self.the_forest().predicted_improvement(chosen)
        if only is None:
            self.dc = dc
        else:
            self.dc[only] = dc[only]

    def drop_passed(self) -> BoolArray:
        """Drop the candidates the robot has passed (never offered again); the live ones."""
        self.alive &= self.space.unpassed(self.position, self.the_forest().cand_index)
        return self.alive

    def moved(self, position: Point, forecast: Forecast[Point] | None) -> None:
        """The robot is at ``position`` and moves on per ``forecast`` (None: not said)."""
        self.position = position
        self.forecast = forecast
        if self.forest is not None:
            self.drop_passed()

    def heading(self) -> tuple[Point | None, float]:
        """(heading, speed [m/s]) of the robot from :attr:`position`, by its forecast
        (heading None: it stands). Not told: on at v_max towards the exact point."""
        forecast = self.forecast
        if forecast is None:
            return self.space.point(self.space.tables.n - 1), self.world.v_max
        if forecast.heading is None:
            return None, 0.0
        return forecast.heading, forecast.speed

    def travel(self, evaluations: int) -> tuple[Point | None, float]:
        """(heading, metres): where the robot drives from :attr:`position`, by
        :meth:`heading`, while ``evaluations`` are charged (tau each)."""
        heading, speed = self.heading()
        return heading, speed * self.settings.tau * evaluations

    # -- the incumbent rule, once ------------------------------------------------------------

    def plan_costs(self) -> FloatArray:
        """C_temp of every candidate, then the hallway now [s from the origin]: the plans the
        incumbent rule chooses FP* from (index ``n_candidates`` is the hallway)."""
        return np.append(self.the_forest().c_temp, self._hallway_cost())

    def best_plan(
        self,
        known: BoolArray,
        start: int,
        *,
        hallway: bool = True,
        costs: FloatArray | None = None,
    ) -> int:
        """FP* by the incumbent rule (:func:`~pacexec._planning.incumbent.keep_incumbent`)
        among the ``known`` candidates (a mask over the forest's), and the hallway now where
        allowed and ``hallway``, from the incumbent ``start``; ``costs``: :meth:`plan_costs`
        if already at hand."""
        if not hallway:
            return keep_incumbent(self.the_forest().c_temp, known, start)
        costs = self.plan_costs() if costs is None else costs
        return keep_incumbent(costs, np.append(known, self.world.detour_now), start)

    def is_hallway(self, plan: int) -> bool:
        """Whether index ``plan`` of :meth:`plan_costs` is the hallway (after cycle 0)."""
        return self.forest is not None and plan == self.forest.n_candidates

    # -- how a step ends -----------------------------------------------------------------

    def hallway_proven(self) -> bool:
        """Whether the hallway now is proven cheaper than every plan that looks, before
        cycle 0 (:func:`hallway_proven`, from the origin)."""
        return self.forest is None and hallway_proven(
            self.world, self.space, self.origin, self.belief
        )

    def end_cycle(self, charged: float, *, start: int | None = None) -> CycleReport[Point]:
        """The end of a whole cycle, for every schedule: FP* by the incumbent rule from
        ``start`` (the FP* the cycle began with if None), C_new, the FSS test, the report
        with ``cycle_time`` ``charged``; the next step is the next cycle's (or none)."""
        forest = self.the_forest()
        alive = self.drop_passed()
        costs = self.plan_costs()
        self.fp_star = self.best_plan(alive, self.fp_star if start is None else start, costs=costs)
        self.c_fp_star = float(costs[self.fp_star])
        c_new = forest.c_temp - self.dc
        self.fss &= alive & (c_new < self.c_fp_star)
        fss = np.flatnonzero(self.fss)
        exhausted = not bool(np.any(forest.open_counts()[fss] > 0))
        report = self._report(
            fss,
            c_new,
            c_exp_next=self.settings.tau * forest.evaluations(self.fss),
            cycle_time=charged,
            exhausted=exhausted,
        )
        self.cycle += 1
        if exhausted:
            self.done = True
        return report

    def mid_report(
        self,
        fp_star: int,
        known: BoolArray,
        charged: float,
        *,
        pending: int,
        rest: float,
        bracketed: bool,
    ) -> CycleReport[Point]:
        """A report in the middle of a sliced cycle: FP* is ``fp_star``; a ``known`` candidate
        (evaluated in cycle 0, refined in a refinement cycle) leaves the FSS for good when
        C_new >= C_FP*; ``rest`` is the modelled cost of the cycle's remaining steps."""
        forest = self.the_forest()
        self.fp_star = fp_star
        self.c_fp_star = float(self.plan_costs()[fp_star])
        c_new = forest.c_temp - self.dc
        self.fss &= self.alive & ~(known & (c_new >= self.c_fp_star))
        fss = np.flatnonzero(self.fss)
        # unevaluated candidates of cycle 0 have no C_new yet; unrefined ones keep theirs
        scored = fss[known[fss]] if self.cycle == 0 else fss
        return self._report(
            scored,
            c_new,
            c_exp_next=rest,
            cycle_time=charged,
            exhausted=False,
            pending=pending,
            fp_star_bracketed=bracketed,
        )

    # -- reading the state ---------------------------------------------------------------

    def the_forest(self) -> PlanForest[Point]:
        """The forest; RuntimeError before cycle 0's first step."""
        if self.forest is None:
            raise RuntimeError("the episode has not run its first cycle yet")
        return self.forest

    def point(self, candidate: int) -> Point:
        """Candidate ``candidate``'s first observation point."""
        return self.space.point(int(self.the_forest().cand_index[candidate]))

    def incumbent(self) -> Plan[Point]:
        """FP*'s full plan tree and its cost (C_FP*, from the origin)."""
        forest = self.the_forest()
        if self.is_hallway(self.fp_star):
            return Plan(
                origin=self.origin,
                cost=self.c_fp_star,
                root=PlanHallway(self.position, self.belief),
            )
        return forest.plan(self.fp_star)

    def _hallway_cost(self) -> float:
        """The hallway from where the robot stands, from the origin; inf where not allowed."""
        world = self.world
        if not world.detour_now:
            return math.inf
        travelled = world.distance(self.origin, self.position) / world.v_max
        return travelled + self.space.hallway_time(self.position)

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
        if scored.size:
            star = int(scored[np.argmin(c_new[scored])])
            p_star: Point | None = self.point(star)
            min_c_new = float(c_new[star])
        else:
            p_star, min_c_new = None, math.inf
        hallway = self.is_hallway(self.fp_star)
        members = np.flatnonzero(self.fss)
        return CycleReport(
            episode=self.number,
            cycle=self.cycle,
            origin=self.origin,
            fss=tuple(self.point(int(c)) for c in members),
            c_new=tuple(np.where(np.isin(members, scored), c_new[members], math.inf).tolist()),
            p_star=p_star,
            min_c_new=min_c_new,
            c_fp_star=self.c_fp_star,
            fp_star_first=self.position if hallway else self.point(self.fp_star),
            c_exp_next=c_exp_next,
            cycle_time=cycle_time,
            exhausted=exhausted,
            pending=pending,
            fp_star_bracketed=fp_star_bracketed,
            fp_star_hallway=hallway,
        )


class CycleSchedule(Protocol[Point]):
    """How an episode's cycles run: one step on the state a call, ending with its report."""

    async def step(self, state: EpisodeState[Point]) -> CycleReport[Point]:
        """Run one step of ``state``'s current cycle (charging it) and return its report."""
        ...


class WholeCycles(Generic[Point]):
    """The plain planner's schedule: a whole cycle a step (docs/model.md, section 3)."""

    async def step(self, state: EpisodeState[Point]) -> CycleReport[Point]:
        """Cycle 0: evaluate every candidate (K evaluations each); a later cycle: expand every
        open node of the live FSS candidates and predict their dC anew."""
        settings = state.settings
        work: Callable[[], None]
        if state.hallway_proven():
            # Cycle 0 decided by the bound: charged as its pass over the candidates; the
            # forest is built for the books only. No look can beat the hallway, so the FSS is
            # empty and the incumbent rule picks the hallway (a look's C_temp is the cost of
            # one of its plans, at least its bound); nothing is left to refine.
            n = state.space.first_looks(state.origin).size

            def work() -> None:
                state.start()
                state.fss[:] = False

            charged = await state.charge(work, settings.tau * bound_evaluations(settings, n))
            return state.end_cycle(charged)
        if state.forest is None:
            evaluations = settings.n_bins * state.space.first_looks(state.origin).size

            def work() -> None:
                state.start()

        else:
            expand = state.fss & state.alive
            evaluations = state.forest.evaluations(expand)

            def work() -> None:
                state.expand(expand)
                state.set_dc(expand)

        charged = await state.charge(work, settings.tau * evaluations)
        return state.end_cycle(charged)
