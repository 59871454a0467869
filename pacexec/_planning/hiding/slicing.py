"""Acting while planning: cycle 0 of an episode evaluated in slices (docs/model.md, section 7).

:class:`SlicedPlanner` is an :class:`~pacexec._planning.planner.AnytimePlanner` whose episodes
(:class:`SlicedEpisode`) run cycle 0 as a sequence of **slices**, each evaluating **one
candidate** (K evaluations, tau K = 0.4 s at the shipped speed) and ending with a
:class:`~pacexec._planning.report.CycleReport`. Cycles 1, 2, ... run as the planner's own, one
candidate a slice (:mod:`pacexec._planning.hiding.refining`; ``refine="whole"``: unchanged).

Why one candidate a slice: a candidate is the smallest unit whose C_temp can be known exactly
(its K bins together make F of its open node); at the shipped speed it is 0.4 s of modelled
compute, in which the robot drives 0.2 m, less than the grid spacing (0.5 m), so the robot can
advance past each candidate about as soon as that candidate is dropped, and a report comes at
least every ~0.5 s (the issue's bound), which keeps the consistency criterion's target fresh.

The rules of a slice (exact by construction):

- A candidate not evaluated yet counts as in the FSS (so the robot never passes it); an
  evaluated one leaves the FSS when C_new >= C_FP* and never returns (C_FP* only falls as more
  candidates are known). x* (the root's feasible plan) is known from the start, in closed form:
  it is the initial FP*.
- FP* is recomputed among the evaluated candidates as the whole cycle does it: the smallest x
  with the least C_temp, if strictly cheaper than x*'s plan, else x*. When the last candidate
  has been evaluated, the report is made by the episode's one end-of-cycle code from the same
  state, so the finished sliced cycle gives exactly the whole cycle's FSS, FP*, C_temp, dC,
  C_new and report (``tests/planning/test_slicing.py``), and charges exactly the same number of
  evaluations (K x candidates, x* included).
- Mid-cycle reports: ``fss`` holds the unevaluated candidates too; ``p_star`` and
  ``min_c_new`` are over the evaluated FSS members only (None / inf when there is none);
  ``c_exp_next`` is the modelled cost of the rest of cycle 0 (the remaining slices), which is
  what refining more would cost next; ``pending`` counts the unevaluated candidates and
  ``fp_star_bracketed`` says whether FP*'s grid neighbours are evaluated (with the hallway as
  FP*: whether the likely incumbent is evaluated, or else the best look bracketed);
  ``exhausted`` is False. A commitment criterion should not commit on a partial report
  unless it is settled or FP* is bracketed (see
  :func:`pacexec._executive.criteria.hiding_commitment`).

The order, which only decides *when* things are known, never *what* (measured in
``benchmarks/RESULTS.md``, "Hiding planning behind acting"):

1. **The nearest candidate** (at x0, or the robot's own point after an "unknown"): the robot
   cannot move before it is known and dropped; when x*'s plan alone drops it (high p), the
   robot moves after one slice.
2. **The likely incumbent.** A *coarse pass* (:func:`.coarse.coarse_costs`) prices every
   candidate with its unknown outcome as one bin (the posterior's p given "unknown" taken as
   (p - P(passable)) / P(unknown), i.e. classifications taken as right): two normal CDFs a
   candidate instead of the ~2K + 2 of one evaluation. Its argmin is the exact cycle-0
   incumbent in 96 % of 3,000 random (p, sigma, origin) and within one grid point in the rest.
   It runs in this second slice, charged ``ceil(2 n / (2K + 2))`` evaluations (3 at the
   shipped grid: 0.15 s) out of x*'s K, which x* itself does not need; the rest of x*'s budget
   is charged with the last slice, so the cycle's total is unchanged. When the hallway now is
   cheaper than x*'s plan from the start (:func:`.coarse.hallway_holds`), the hallway is the
   first FP* and evaluating the nearest candidate frees the robot only if that look beats it,
   so the coarse pass runs in the first slice, beside the nearest candidate. A ``hint`` (a prepared
   incumbent, :mod:`pacexec._planning.hiding.prepare`) replaces the coarse pass (x*'s whole budget
   goes last).
   Evaluating the incumbent lowers C_FP* at once, so the near candidates, whose C_new is above
   it, leave the FSS as soon as they are evaluated.
3. Then **nearest first** while the robot could reach the nearest unevaluated candidate
   within three slices and no evaluated candidate still in the FSS stops it before that one;
   otherwise **bracketing**: the unevaluated grid neighbours of FP* (following a cheaper
   neighbour), so that FP* becomes a confirmed local minimum (C_temp is unimodal along the
   grid on every world we tried), which is what lets a criterion commit before the end of
   cycle 0 when the robot is blocked anyway.

With ``guess="nearest"`` and no hint the order is nearest first only (the issue's first try).
On the virtual clock with ``timing="modelled"`` every slice charges its K evaluations; the
forest is built at the first slice (its values are revealed one candidate a slice). With
``timing="measured"`` the first slice is charged the CPU time of building the forest and the
others next to nothing, which is what really happens.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar, Generic, Literal

import numpy as np
from numpy.typing import NDArray

from ..._model.belief import Belief
from ..._model.candidates import TOLERANCE, CandidateSpace, PlanningWorld
from ..._model.space import Point
from ..episode import EpisodeState, WholeCycles
from ..planner import AnytimeEpisode, AnytimePlanner
from ..plans.forest import PlanForest
from ..predictor import ImprovementPredictor
from ..report import CycleReport
from ..settings import PlannerSettings
from .coarse import coarse_evaluations, coarse_incumbent, hallway_holds
from .refining import SlicedRefinement

if TYPE_CHECKING:
    from .prepare import Preparation

__all__ = ["Confirm", "Guess", "Refine", "SlicedEpisode", "SlicedFirstCycle", "SlicedPlanner"]

BoolArray = NDArray[np.bool_]

Guess = Literal["coarse", "nearest"]
"""How a sliced cycle 0 finds its likely incumbent without a hint."""
Confirm = Literal["bracket", "likely"]
"""When a partial report calls FP* bracketed (see :class:`SlicedPlanner`)."""
Refine = Literal["sliced", "whole"]
"""How refinement cycles (n >= 1) run: a slice per candidate (:mod:`.refining`) or whole."""


# -- the planner -----------------------------------------------------------------------------


class SlicedPlanner(AnytimePlanner[Point]):
    """An :class:`AnytimePlanner` whose cycle 0 runs in slices (see the module docstring).

    ``guess`` says how an episode without a hint finds its likely incumbent: ``"coarse"``
    (the coarse pass) or ``"nearest"`` (none: nearest first). ``confirm`` says when a partial
    report calls FP* bracketed (``fp_star_bracketed``): ``"bracket"`` (the default) when its
    grid neighbours are evaluated; ``"likely"`` also when FP* is the episode's likely
    incumbent (the coarse pass's or the prepared hint), evaluated: a variant measured in
    ``benchmarks/RESULTS.md`` (``benchmarks/confirm_variant.py``), which commits sooner when
    the robot is blocked, and whose mid-cycle FP* is not the finished cycle's in the worlds
    where the likely incumbent is one grid point off. ``refine`` says how cycles 1, 2, ...
    run: ``"sliced"`` (the default) one candidate a slice with a report after each
    (:mod:`pacexec._planning.hiding.refining`), ``"whole"`` as the plain planner runs them.
    """

    reports_slices: ClassVar[bool] = True
    """Its reports may be partial cycles (a strategy must read them as such)."""

    def __init__(
        self,
        world: PlanningWorld[Point],
        predictor: ImprovementPredictor | None = None,
        *,
        settings: PlannerSettings | None = None,
        guess: Guess = "coarse",
        confirm: Confirm = "bracket",
        refine: Refine = "sliced",
    ) -> None:
        super().__init__(world, predictor, settings=settings)
        if guess not in ("coarse", "nearest"):
            raise ValueError(f"guess must be coarse or nearest; got {guess!r}")
        if confirm not in ("bracket", "likely"):
            raise ValueError(f"confirm must be bracket or likely; got {confirm!r}")
        self.guess: Guess = guess
        if refine not in ("sliced", "whole"):
            raise ValueError(f"refine must be sliced or whole; got {refine!r}")
        self.confirm: Confirm = confirm
        self.refine: Refine = refine

    def episode(
        self, position: Point, belief: Belief, *, number: int = 1, hint: Point | None = None
    ) -> SlicedEpisode[Point]:
        """Start an episode; ``hint`` is a likely first observation point of FP* (or None)."""
        return SlicedEpisode(self, position, belief, number, hint)

    def preparation(self, episode: object) -> Preparation[Point] | None:
        """What to prepare while the robot executes ``episode``'s FP* (planning while acting).

        None unless ``episode`` is one of this planner's with a cycle run.
        """
        from .prepare import Preparation  # noqa: PLC0415

        if not isinstance(episode, SlicedEpisode) or episode.fp_star_plan is None:
            return None
        return Preparation.of(self, episode.fp_star_plan)

    def __repr__(self) -> str:
        return (
            f"Sliced{super().__repr__()[:-1]}, guess={self.guess!r}, confirm={self.confirm!r}, "
            f"refine={self.refine!r})"
        )


class SlicedEpisode(AnytimeEpisode[Point]):
    """An :class:`~pacexec._planning.planner.AnytimeEpisode` whose cycle 0 runs in slices
    (:class:`SlicedFirstCycle`) and whose refinement cycles run a slice per candidate
    (:class:`~.refining.SlicedRefinement`; with ``refine="whole"`` as the plain planner's).

    It only chooses the schedules: the state they drive is the plain episode's.
    """

    def __init__(
        self,
        planner: SlicedPlanner[Point],
        origin: Point,
        belief: Belief,
        number: int,
        hint: Point | None = None,
    ) -> None:
        point = None if hint is None else planner.world.as_point(hint)
        first: SlicedFirstCycle[Point] = SlicedFirstCycle(planner.guess, planner.confirm, point)
        refining: SlicedRefinement[Point] | None = (
            SlicedRefinement() if planner.refine == "sliced" else None
        )
        super().__init__(
            planner, origin, belief, number, first=first, refine=refining,
            booked=True, keep_plans=True,
        )  # fmt: skip
        self.hint: Point | None = point
        self._first = first
        self._refining = refining

    @property
    def slices(self) -> int:
        """Slices run so far (of cycle 0 and of sliced refinement cycles)."""
        refined = 0 if self._refining is None else self._refining.slices
        return self._first.slices + refined

    @property
    def order(self) -> list[Point]:
        """First observation points in the order cycle 0 evaluated them."""
        return self._first.order

    @property
    def refinement_order(self) -> list[tuple[Point, ...]]:
        """For each finished sliced refinement cycle, its candidates in the order refined."""
        return [] if self._refining is None else self._refining.order

    def __repr__(self) -> str:
        return f"{super().__repr__()[:-1]}, slices={self.slices})"


class SlicedFirstCycle(Generic[Point]):
    """The schedule of a cycle 0 run a candidate a slice (the module docstring's rules).

    ``guess`` and ``confirm`` are :class:`SlicedPlanner`'s; ``hint`` a likely first
    observation point of FP* (or None). An episode at x* (one candidate) runs cycle 0 whole.
    """

    def __init__(self, guess: Guess, confirm: Confirm, hint: Point | None) -> None:
        self.guess: Guess = guess
        self.confirm: Confirm = confirm
        self.hint = hint
        self.slices = 0
        """Slices run so far."""
        self.order: list[Point] = []
        """First observation points in the order they were evaluated."""
        self._evaluated: BoolArray = np.empty(0, dtype=bool)
        self._likely: int | None = None  # the likely incumbent (the coarse pass's, the hint's)
        self._coarse_slice = -1  # the slice that runs the coarse pass (-1: none)
        self._leftover = 0  # evaluations of x*'s budget still to charge (with the last slice)
        self._whole: WholeCycles[Point] = WholeCycles()

    async def step(self, state: EpisodeState[Point]) -> CycleReport[Point]:
        """One slice: evaluate one candidate; the last one ends the cycle as a whole one."""
        settings = state.settings
        n_candidates = state.space.first_looks(state.origin).size
        if n_candidates <= 1 or state.hallway_proven():  # at x*, or nothing to evaluate
            return await self._whole.step(state)
        k = settings.n_bins
        first = state.forest is None
        if not first:
            state.drop_passed()
        remaining = n_candidates - 1 if first else int(np.count_nonzero(~self._evaluated))
        if first and self.hint is None and self.guess == "coarse":
            # While the hallway holds the robot, evaluating the nearest candidate frees it only
            # if that look beats the hallway; the guess is needed as soon, so it runs at once.
            hallway = hallway_holds(state.world, state.space, state.origin, state.belief)
            self._coarse_slice = 0 if hallway else 1
        # the coarse pass runs in the slice that needs the guess: the second one, or the first
        # while the hallway is the root's FP*
        coarse = self.slices == self._coarse_slice
        extra = coarse_evaluations(settings, n_candidates - 1) if coarse else 0
        if coarse:
            self._leftover = max(k - extra, 0)
        elif first:
            self._leftover = k
        last = remaining == 1
        evaluations = k + extra + (self._leftover if last else 0)

        # Which candidate a slice evaluates is decided in the loop's thread, from the robot
        # position of the last report read (the same on the wall clock, where work runs in a
        # worker thread while the executive reads reports): before the slice, or for the
        # coarse slice right after its pass.
        chosen = None if (first or coarse) else self._next(state, False)
        found: list[int] = []

        def work() -> None:
            if first:
                forest = state.start()
                self._evaluated = np.zeros(forest.n_candidates, dtype=bool)
                self._evaluated[-1] = True  # x*: the root's feasible plan, closed form
                if self.hint is not None:
                    self._likely = nearest_to(forest, state.space, self.hint)
                found.append(self._next(state, True))
            if coarse:
                likely = coarse_incumbent(state.world, state.space, state.origin, state.belief)
                found.append(forest_index(state.the_forest(), likely))

        charged = await state.charge(work, settings.tau * evaluations)
        if first:
            if coarse:
                self._likely = found[1]
            self._evaluate(state, found[0])
        elif coarse:
            self._likely = found[0]
            self._evaluate(state, self._next(state, False))
        else:
            assert chosen is not None
            self._evaluate(state, chosen)
        self.slices += 1
        if bool(np.all(self._evaluated)):
            # The whole cycle's own end: same incumbent rule from x*, same FSS test.
            return state.end_cycle(charged, start=len(self._evaluated) - 1)
        return self._partial(state, charged)

    def _next(self, state: EpisodeState[Point], first: bool) -> int:
        """The next candidate to evaluate (the order of the module docstring)."""
        forest, alive, space = state.the_forest(), state.alive, state.space
        todo = np.flatnonzero(~self._evaluated)
        alive_todo = todo[alive[todo]]
        pool = alive_todo if alive_todo.size else todo  # passed ones (inconsistent robots) last
        nearest = int(
            pool[np.argmin(space.distances_from(state.position, forest.cand_index[pool]))]
        )
        g = self._likely
        if first or g is None:
            return nearest
        if not self._evaluated[g] and alive[g]:
            return g
        settings = state.settings
        # Keep ahead of the robot: the nearest first if the robot could reach it within three
        # slices (the position is the one of the last report read, up to a slice old).
        # (What it could do, not the forecast: the executive may retarget it after each
        # slice of cycle 0, a forecast holds only until the next report.)
        reach = 3.0 * state.world.v_max * settings.tau * settings.n_bins
        distances = space.distances_from(state.position, forest.cand_index)
        nearer = distances < distances[nearest]
        kept_before = bool(np.any(state.fss & self._evaluated & alive & nearer))
        close = distances[nearest] <= reach + TOLERANCE
        inc = state.best_plan(self._known(state), forest.n_candidates - 1)
        hallway = state.is_hallway(inc)  # FP* holds the robot: no nearest to free it
        if close and not hallway and not kept_before:
            return nearest
        if hallway:  # can a look still beat it? bracket the best look evaluated
            inc = self._best_look(state)
        for j in neighbours(forest, space, inc):
            if not self._evaluated[j] and alive[j]:
                return j
        return nearest

    def _evaluate(self, state: EpisodeState[Point], c: int) -> None:
        self._evaluated[c] = True
        self.order.append(state.point(c))

    def _best_look(self, state: EpisodeState[Point]) -> int:
        """The cheapest evaluated live candidate (x* included): the best plan that looks."""
        n = state.the_forest().n_candidates
        return state.best_plan(self._known(state), n - 1, hallway=False)

    def _known(self, state: EpisodeState[Point]) -> BoolArray:
        """The evaluated live candidates, and x* (the feasible plan, always known)."""
        known = self._evaluated & state.alive
        known[-1] = True
        return known

    def _bracketed(self, state: EpisodeState[Point], inc: int) -> bool:
        if self.confirm == "likely" and self._likely == inc:
            return bool(self._evaluated[inc])
        near = neighbours(state.the_forest(), state.space, inc)
        return all(not (state.alive[j] and not self._evaluated[j]) for j in near)

    def _partial(self, state: EpisodeState[Point], charged: float) -> CycleReport[Point]:
        """A report after a slice of cycle 0 (the rules of the module docstring)."""
        settings = state.settings
        state.drop_passed()
        # FP* among the evaluated live candidates and the hallway, by the whole cycle's rule
        inc = state.best_plan(self._known(state), state.the_forest().n_candidates - 1)
        pending = int(np.count_nonzero(~self._evaluated))
        rest = settings.tau * (settings.n_bins * pending + self._leftover)
        return state.mid_report(
            inc, self._evaluated, charged, pending=pending, rest=rest,
            bracketed=self._confirmed(state, inc),
        )  # fmt: skip

    def _confirmed(self, state: EpisodeState[Point], inc: int) -> bool:
        """Whether a partial report may call FP* (index ``inc``) bracketed.

        A look is bracketed when its grid neighbours are evaluated (``confirm="likely"``: also
        when it is the likely incumbent). With the hallway as FP* the question is whether any
        look can still beat it: once the likely incumbent (the coarse pass's argmin, or the
        hint) is evaluated and has not, the likeliest look has had its chance, whatever
        ``confirm`` says; before that, the best look evaluated must be bracketed.
        """
        if not state.is_hallway(inc):
            return self._bracketed(state, inc)
        likely = self._likely
        if likely is not None and bool(self._evaluated[likely]):
            return True
        return self._bracketed(state, self._best_look(state))


# -- the world's geometry, by candidate of an episode's forest --------------------------------


def forest_index(forest: PlanForest[Point], candidate: int) -> int:
    """The forest's index of the world's candidate ``candidate`` (one it may look at)."""
    return int(np.searchsorted(forest.cand_index, candidate))


def neighbours(forest: PlanForest[Point], space: CandidateSpace[Point], c: int) -> list[int]:
    """The forest's candidates next to its candidate ``c`` in the world, ascending."""
    near = space.neighbours(int(forest.cand_index[c]))
    at = np.searchsorted(forest.cand_index, near)
    held = at < forest.n_candidates
    held[held] = forest.cand_index[at[held]] == near[held]
    return [int(j) for j in at[held]]


def nearest_to(forest: PlanForest[Point], space: CandidateSpace[Point], point: Point) -> int:
    """The forest's candidate nearest ``point``."""
    return int(np.argmin(np.abs(space.distances_from(point, forest.cand_index))))
