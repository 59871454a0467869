"""Acting while planning in refinement cycles too: cycle n >= 1 refined one candidate a slice.

A refinement cycle of :class:`~pacexec._planning.planner.AnytimePlanner` expands every open
node of every FSS candidate, then recomputes FP*, dC, C_new and the FSS. Run whole, it is one
step the executive cannot see into: at the shipped speed cycle 1 from x0 at p 0.4 takes 7.2 s,
and a robot that reaches target_min before it ends stands there (the paper's case 2-a; the
idle that `benchmarks/RESULTS.md` traced at p 0.35-0.4). :class:`RefinementCycle` runs the
same cycle as one **slice per candidate** (that candidate's open nodes, the same evaluations),
with a report after each:

- **What a slice knows.** A refined candidate has its new C_temp and its new dC; one not
  refined yet keeps its C_temp and dC from the cycle before, which are valid (C_temp is the
  cost of a fully specified plan; dC the prediction made for it). FP* is the whole cycle's
  rule over these values (from the cycle's first incumbent: the cheapest live candidate if
  strictly cheaper). A **refined** candidate leaves the FSS when C_new >= C_FP*; since C_FP*
  only falls, the finished cycle drops it too. An unrefined one stays: its C_new may still
  fall below C_FP* when it is refined.
- **The finished cycle is the whole one.** The trees of the candidates are independent, so
  refining them one at a time builds the same trees; the last slice recomputes dC over the
  cycle's candidates and runs the episode's one end-of-cycle code from the cycle's first
  incumbent: same FSS, FP*, C_temp, dC, C_new, evaluations (``tests/planning/
  test_refining.py``).
- **The order decides only when things are known.** The candidate with the least C_new (the
  one predicted to be cheapest once refined, so C_FP* falls soonest, and with it the bar every
  other candidate must pass) among those that will still be ahead of the robot when its slice
  ends, the robot moving from where the executive last saw it as the executive's
  :class:`~pacexec._planning.report.Forecast` says (towards its motion target at v_max, where
  it stops, or standing): held behind the FSS, the robot passes none of them (then every
  candidate qualifies, and this is p*); after a commitment that lets it drive on
  (``Strategy.provisional``) a candidate it would pass first is not worth refining. Without a
  forecast (a planner driven by hand) the robot is taken to drive on at v_max towards the
  exact point. When none qualifies: p* first, then nearest first (the candidate that stops
  the robot is the one whose refinement may free it); passed candidates last.
- **Why one candidate a slice**, not finer: a candidate's C_temp is known only when all its
  open nodes are (their costs back up to its root together). At the shipped speed a slice is
  2-5 s from x0 (40-104 evaluations), shorter in later episodes; finer slices would be open
  nodes, whose partial trees say nothing the criterion can use.

Mid-cycle reports carry ``pending`` (the candidates not refined yet, > 0), ``c_exp_next`` (the
modelled cost of the rest of the cycle), and ``min_c_new`` / ``p_star`` over every FSS member;
``fp_star_bracketed`` is True (every candidate has been evaluated since cycle 0).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Generic

import numpy as np
from numpy.typing import NDArray

from ..._model.space import Point
from ..episode import EpisodeState
from ..plans.forest import PlanForest
from ..report import CycleReport

__all__ = ["RefinementCycle", "SlicedRefinement"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


@dataclass(slots=True)
class RefinementCycle(Generic[Point]):
    """The state of one refinement cycle run in slices (module docstring)."""

    expand: BoolArray
    """The candidates the whole cycle expands: the FSS and live ones at its start."""
    incumbent: int
    """FP* at the cycle's start: the end-of-cycle rule starts from it."""
    todo: list[int]
    """Candidates not refined yet."""
    order: list[Point] = field(default_factory=list)
    """First observation points in the order the cycle refined them."""

    @classmethod
    def start(cls, fss: BoolArray, alive: BoolArray, incumbent: int) -> RefinementCycle[Any]:
        expand = fss & alive
        todo = [int(c) for c in np.flatnonzero(expand)]
        return cls(expand=expand, incumbent=incumbent, todo=todo)

    @property
    def refined(self) -> BoolArray:
        """The cycle's candidates refined so far."""
        return self.expand & ~self.mask(*self.todo)

    def next(self, state: EpisodeState[Point]) -> int:
        """The next candidate to refine (the order of the module docstring): the least C_new
        among the candidates still ahead of the robot when the slice would end, the robot
        moving on from where it was last seen by the executive's forecast
        (:meth:`~pacexec._planning.episode.EpisodeState.travel`); else p* first, then nearest
        first."""
        forest, space, dc, alive = state.the_forest(), state.space, state.dc, state.alive
        position = state.position
        ahead = []
        for c in self.todo:
            if alive[c]:
                heading, drive = state.travel(forest.evaluations(self.mask(c)))
                if space.unpassed_after(position, forest.cand_index[[c]], heading, drive)[0]:
                    ahead.append(c)
        if ahead:
            c_new = forest.c_temp[ahead] - dc[ahead]
            return ahead[int(np.argmin(c_new))]
        if len(self.order) == 0:
            c_new = forest.c_temp[self.todo] - dc[self.todo]
            return self.todo[int(np.argmin(c_new))]  # p*; ties to the smaller x
        live = np.asarray([c for c in self.todo if alive[c]], dtype=np.intp)
        if live.size == 0:
            return self.todo[0]
        return int(live[np.argmin(space.distances_from(position, forest.cand_index[live]))])

    def mask(self, *candidates: int) -> BoolArray:
        """The boolean mask of ``candidates`` over every candidate of the episode."""
        chosen = np.zeros(self.expand.shape, dtype=bool)
        chosen[list(candidates)] = True
        return chosen

    def done(self, point: Point, c: int) -> None:
        """Candidate ``c``, at ``point``, has been refined."""
        self.todo.remove(c)
        self.order.append(point)

    def rest_evaluations(self, forest: PlanForest[Any]) -> int:
        """Evaluations of the slices still to run (each candidate's open nodes)."""
        return forest.evaluations(self.mask(*self.todo)) if self.todo else 0


class SlicedRefinement(Generic[Point]):
    """The schedule of refinement cycles run a slice per candidate (module docstring)."""

    def __init__(self) -> None:
        self.cycle: RefinementCycle[Point] | None = None
        """The cycle in progress (None between cycles)."""
        self.order: list[tuple[Point, ...]] = []
        """For each finished cycle, its candidates in the order refined."""
        self.slices = 0
        """Slices run so far."""

    async def step(self, state: EpisodeState[Point]) -> CycleReport[Point]:
        """One slice: refine one candidate; the last one ends the cycle as a whole one."""
        forest = state.the_forest()
        tau = state.settings.tau
        alive = state.drop_passed()
        cycle = self.cycle
        if cycle is None:
            cycle = self.cycle = RefinementCycle.start(state.fss, alive, state.fp_star)
        c = cycle.next(state)
        one = cycle.mask(c)

        def work() -> None:
            state.expand(one)

        charged = await state.charge(work, tau * forest.evaluations(one))
        cycle.done(state.point(c), c)
        state.set_dc(one, only=c)
        self.slices += 1
        if cycle.todo:
            alive = state.drop_passed()
            return state.mid_report(
                state.best_plan(alive, cycle.incumbent), cycle.refined, charged,
                pending=len(cycle.todo), rest=tau * cycle.rest_evaluations(forest),
                bracketed=True,
            )  # fmt: skip
        # The whole cycle's own end: dC of its candidates, the incumbent rule from the
        # cycle's first incumbent, the same FSS test.
        self.cycle = None
        self.order.append(tuple(cycle.order))
        state.set_dc(cycle.expand)
        return state.end_cycle(charged, start=cycle.incumbent)
