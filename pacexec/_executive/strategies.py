"""Strategies: a consistency and a commitment criterion, and the built-in ones by name.

=============  ===============================  =============================================
strategy       consistency (where to head)      commitment (when to stop refining)
=============  ===============================  =============================================
``parallel``   target_min                       the paper's cases 1 / 2-a / 2-b
``sequential`` stand still                      min C_new + C_exp >= C_FP*
``oracle``     target_min                       never, until settled or exhausted; its
                                                planner runs with ``timing="none"``
``naive``      p*'s first observation point     the paper's cases 1 / 2-a / 2-b
``hiding``     expected gain                    :func:`hiding_commitment`; sliced cycles
               (:class:`ExpectedGain`), after   and planning while acting (docs/model.md, 7)
               every slice of a sliced cycle
``sliced``     the same                         the same; no preparation (lever 1 alone)
``prepared``   the same                         the same; nearest-first slices, prepared
                                                hints (lever 2 on plain slicing)
``sliced-      the same                         the same; nearest-first slices, nothing
nearest``                                       prepared
``goodwin``    FP*'s first point or stand       Goodwin (1994): rates of improvement
=============  ===============================  =============================================

Every strategy commits at once when the FSS is empty or holds only FP*'s first observation
point ("settled"), and when the planner has nothing left to refine ("exhausted").

**Why the ``hiding`` family heads by expected gain.** The paper's strict criterion lets the
robot move only where no remaining candidate loses anything; in 2-D that is often nowhere (the
candidates lie in several directions), and the robot stands while it plans. Expected gain
drives where the candidate the planner is likely to choose gains most, weighted by the
planner's own C_new, and pays for turning round. Measured against strict, each with
``hiding``'s levers (benchmarks/RESULTS.md, "Expected gain, the default of ``hiding``"):
wherever looking pays it saves 2.4-5.2 s a mission on the office map, 0.3-0.4 s round the
corner and 0.15-1.18 s in the default corridor world (N = 500 worlds a p, paired), and it
is never slower; it wins 24 of the 25 cells of the office regime map (p x tau), without
dithering at the shipped speed (at most 0.12 heading reversals a mission). Without
:func:`hiding_commitment`'s rule for short motions it would lose 1.1 s a mission at p 0.55
in the corridor. ``parallel`` and ``oracle`` keep the paper's strict criterion: they
are the paper's method and its bound. ``consistency: strict`` (or ``--consistency strict``)
gives ``hiding`` the strict one again.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Literal, get_args

from .._model.space import Point, WorldModel
from .._planning.report import CycleReport
from .._planning.settings import Timing
from .criteria import (
    Commitment,
    Consistency,
    CycleView,
    assess,
    free_commitment,
    goodwin_commitment,
    hiding_commitment,
    paper_commitment,
    sequential_commitment,
    stand_still,
    towards_fp_star_goodwin,
    towards_p_star,
    towards_target_min,
)
from .targeting import Clusters, ExpectedGain, Stand, TargetCriterion, retarget

__all__ = [
    "CONSISTENCY_NAMES",
    "DEFAULT_STRATEGY",
    "STRATEGIES",
    "STRATEGY_NAMES",
    "ConsistencyName",
    "Strategy",
    "StrategyName",
    "consistency_name",
    "get_strategy",
    "with_consistency",
]

StrategyName = Literal[
    "parallel",
    "sequential",
    "oracle",
    "naive",
    "hiding",
    "sliced",
    "prepared",
    "sliced-nearest",
    "goodwin",
]
"""The names of the built-in strategies (scenario files and the CLI accept these)."""

STRATEGY_NAMES: tuple[StrategyName, ...] = get_args(StrategyName)

DEFAULT_STRATEGY: StrategyName = "hiding"
"""The strategy of the CLI, of scenario files and of :class:`~pacexec.Executive` when none is
named: the fastest in every figure of ``benchmarks/RESULTS.md``."""


@dataclass(frozen=True, slots=True)
class Strategy:
    """A way of scheduling planning and action: two criteria and, optionally, planner timing.

    Bring your own by combining your criteria, e.g.
    ``Strategy("cautious", consistency=stand_still, commitment=paper_commitment)``.
    """

    name: str
    consistency: Consistency
    commitment: Commitment
    planner_timing: Timing | None = None
    """Overrides the scenario's planner timing (the oracle plans with ``"none"``)."""
    slicing: bool = False
    """Plan with a sliced cycle 0 (:class:`~pacexec.SlicedPlanner`; docs/model.md, section 7): a
    report after each candidate. Needs the default planner factory."""
    preparing: bool = False
    """Prepare the episode after an "unknown" outcome while FP* is executed (planning while
    acting, :mod:`pacexec._planning.hiding.prepare`); needs a planner with ``preparation`` (the
    sliced one)."""
    guess: Literal["coarse", "nearest"] = "coarse"
    """How a sliced cycle 0 without a prepared hint finds its likely incumbent."""
    provisional: bool = False
    """After the commitment keep refining while the robot drives to the observation point,
    and observe at the planner's FP* if it moves to a point still ahead: the commitment is
    final on arrival. Off in the built-in strategies (measured in ``benchmarks/RESULTS.md``,
    "Acting on the commitment"); the preparation then starts on arrival."""
    refine: Literal["sliced", "whole"] = "sliced"
    """How a sliced planner runs refinement cycles: one candidate a slice, or whole (the
    built-in strategies slice them; ``"whole"`` is what they did before, for comparison)."""
    regret: float = 0.0
    """The consistency criterion's allowance [m]: the robot may head for points that cost a
    remaining candidate at most this much extra path (the bounded-regret criterion; 0, the
    built-in strategies' value, is the paper's strict one). target_min, D_to_min and so the
    commitment follow it."""

    def __post_init__(self) -> None:
        if not (math.isfinite(self.regret) and self.regret >= 0.0):
            raise ValueError(f"a strategy's regret must be a finite number >= 0; got {self.regret}")

    def assess(
        self,
        report: CycleReport[Point],
        position: Point,
        world: WorldModel[Point],
        *,
        came_from: Point | None = None,
    ) -> CycleView[Point]:
        """The view of ``report`` both criteria read: :func:`~pacexec.assess` with this
        strategy's regret (and ``came_from``, where the robot's last move began), its target_min and
        D_to_min those of the consistency criterion when that chooses its own target (a
        :class:`~pacexec.TargetCriterion`: :func:`~pacexec._executive.targeting.retarget`)."""
        view = assess(report, position, world, regret=self.regret, came_from=came_from)
        return retarget(view, self.consistency)

    def for_mission(self) -> Strategy:
        """This strategy with its own copy of a criterion that remembers
        (:meth:`TargetCriterion.fresh`): a mission's criterion forgets nothing another
        mission told it, and no two missions share its memory."""
        if isinstance(self.consistency, TargetCriterion):
            return dataclasses.replace(self, consistency=self.consistency.fresh())
        return self

    def check_planner(self, planner: object) -> None:
        """Raise ValueError, naming both, unless ``planner`` gives what this strategy needs.

        A planner says what it offers by ``reports_slices`` (its reports may be partial
        cycles: :class:`~pacexec.SlicedPlanner`) and ``preparation`` (planning while acting);
        a planner without ``reports_slices`` reports whole cycles. A slicing strategy needs a
        planner that slices; a strategy that reads only whole cycles must not get partial ones (it
        would take the first slice for a finished cycle and commit on it); a preparing
        strategy needs ``preparation``.
        """
        name = type(planner).__name__
        slices = bool(getattr(planner, "reports_slices", False))
        if self.slicing and not slices:
            raise ValueError(
                f"strategy {self.name!r} slices its first cycle and needs a planner that "
                f"reports slices (SlicedPlanner); got {name}"
            )
        if slices and not self.slicing:
            raise ValueError(
                f"strategy {self.name!r} reads whole cycles, but {name} reports slices of "
                f"cycles; use AnytimePlanner, or a slicing strategy such as {DEFAULT_STRATEGY!r}"
            )
        if self.preparing and not callable(getattr(planner, "preparation", None)):
            raise ValueError(
                f"strategy {self.name!r} prepares the next episode while acting and needs a "
                f"planner with preparation() (SlicedPlanner); got {name}"
            )


STRATEGIES: dict[str, Strategy] = {
    "parallel": Strategy("parallel", towards_target_min, paper_commitment),
    "sequential": Strategy("sequential", stand_still, sequential_commitment),
    "oracle": Strategy("oracle", towards_target_min, free_commitment, planner_timing="none"),
    "naive": Strategy("naive", towards_p_star, paper_commitment),
    # docs/model.md, section 7: both levers, each alone, and a Goodwin-style baseline; all
    # head by expected gain (the module docstring says why)
    "hiding": Strategy("hiding", ExpectedGain(), hiding_commitment, slicing=True, preparing=True),
    "sliced": Strategy("sliced", ExpectedGain(), hiding_commitment, slicing=True),
    "prepared": Strategy(
        "prepared",
        ExpectedGain(),
        hiding_commitment,
        slicing=True,
        preparing=True,
        guess="nearest",
    ),
    "sliced-nearest": Strategy(
        "sliced-nearest", ExpectedGain(), hiding_commitment, slicing=True, guess="nearest"
    ),
    "goodwin": Strategy("goodwin", towards_fp_star_goodwin, goodwin_commitment),
}
"""The built-in strategies by name."""


def get_strategy(strategy: str | Strategy) -> Strategy:
    """A built-in strategy by name (or ``strategy`` itself); ValueError names the choices."""
    if isinstance(strategy, Strategy):
        return strategy
    try:
        return STRATEGIES[strategy]
    except KeyError:
        choices = ", ".join(STRATEGIES)
        raise ValueError(f"unknown strategy {strategy!r}; expected one of {choices}") from None


ConsistencyName = Literal["strict", "expected-gain", "clusters", "stand"]
"""The consistency criteria a scenario file (``consistency:``) and the CLI (``--consistency``)
name: the paper's strict one (:func:`~pacexec.towards_target_min`: ``parallel``'s and
``oracle``'s), :class:`~pacexec.ExpectedGain` (the ``hiding`` family's),
:class:`~pacexec.Clusters` and :class:`~pacexec.Stand`, each with its defaults
(``benchmarks/RESULTS.md`` compares them)."""

CONSISTENCY_NAMES: tuple[ConsistencyName, ...] = get_args(ConsistencyName)
"""The names :func:`with_consistency` takes, the strict one first."""

_CRITERIA: dict[ConsistencyName, type[TargetCriterion]] = {
    "expected-gain": ExpectedGain,
    "clusters": Clusters,
    "stand": Stand,
}


def _steers_by_the_fss(consistency: Consistency) -> bool:
    """Does this criterion head by the FSS (the strict one or a :class:`TargetCriterion`)?"""
    return consistency is towards_target_min or isinstance(consistency, TargetCriterion)


def with_consistency(strategy: Strategy, name: str) -> Strategy:
    """``strategy`` with the consistency criterion ``name`` (of :data:`CONSISTENCY_NAMES`);
    ValueError names the choices.

    Only a criterion that heads by the FSS is replaced: the strict one
    (:func:`~pacexec.towards_target_min`: ``parallel``, ``oracle``) or one that chooses its own
    target (:class:`TargetCriterion`: the ``hiding`` family's expected gain). A strategy that
    heads elsewhere by design comes back as it is (``sequential`` stands, ``naive`` heads for
    p*, ``goodwin`` for FP*). Each call builds a fresh criterion.
    """
    if name not in CONSISTENCY_NAMES:
        choices = ", ".join(CONSISTENCY_NAMES)
        raise ValueError(f"unknown consistency criterion {name!r}; expected one of {choices}")
    if not _steers_by_the_fss(strategy.consistency):
        return strategy
    criterion = _CRITERIA.get(name)
    return dataclasses.replace(
        strategy, consistency=towards_target_min if criterion is None else criterion()
    )


def consistency_name(strategy: Strategy) -> ConsistencyName | None:
    """The name of ``strategy``'s consistency criterion (of :data:`CONSISTENCY_NAMES`), or
    None for one that heads elsewhere by design or is not a named one."""
    criterion = strategy.consistency
    if criterion is towards_target_min:
        return "strict"
    for name, kind in _CRITERIA.items():
        if type(criterion) is kind:
            return name
    return None
