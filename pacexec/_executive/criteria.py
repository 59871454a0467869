"""The situation at the end of a cycle and the two criteria that decide on it (docs/model.md §5).

:func:`assess` turns a :class:`~pacexec.CycleReport` and the robot's position into a
:class:`CycleView`; a **commitment** criterion answers "stop refining now?" with a
:class:`Verdict`, a **consistency** criterion answers "where to head during the next cycle?".
Both are plain callables, so a user can bring their own.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Generic, Protocol

from .._model.space import Point, WorldModel, at_or_past
from .._planning.report import CycleReport

__all__ = [
    "Commitment",
    "Consistency",
    "CycleView",
    "Verdict",
    "assess",
    "free_commitment",
    "goodwin_commitment",
    "hiding_commitment",
    "paper_commitment",
    "sequential_commitment",
    "stand_still",
    "towards_fp_star_goodwin",
    "towards_p_star",
    "towards_target_min",
]


@dataclass(frozen=True, slots=True, kw_only=True)
class CycleView(Generic[Point]):
    """What a criterion sees at the end of a cycle, with the robot at ``position``.

    Distances are in metres (path lengths in ``world``), times in seconds; see sections 5 and
    8 of docs/model.md.
    """

    report: CycleReport[Point]
    position: Point
    """The robot position r when the report was read."""
    world: WorldModel[Point]
    """The world the points live in (distances and the geometry of consistency)."""
    target_min: Point
    """The farthest point consistent with every FSS point and FP*'s first step, a look at its
    first observation point or the hallway now
    (:meth:`~pacexec._model.space.WorldModel.consistent_target`; on the corridor, the nearest
    of them not behind r, or r while FP* is the hallway)."""
    d_to_min: float
    """The distance from r to target_min (>= 0)."""
    d_all: float
    """v_max * C_exp of the next cycle: how far the robot could drive while it runs."""
    penalty: float
    """(D_all - D_to_min) / v_max when positive, else 0: the time the robot would stand."""
    settled: bool
    """The FSS is empty or holds only FP*'s first observation point (FP* a look): nothing left
    to decide."""
    came_from: Point | None = None
    """Where the robot's last move began (it heads away from there, also once it stands);
    None before it first moved or when nobody said. A criterion that weighs turning round
    reads it."""

    @property
    def v_max(self) -> float:
        """The robot's top speed [m/s] (the world's)."""
        return self.world.v_max

    @property
    def takes_hallway(self) -> bool:
        """Committing now takes the hallway from r without looking (FP* is the hallway now)."""
        return self.report.fp_star_hallway

    @property
    def observation_point(self) -> Point:
        """Where committing now would observe: FP*'s first point, or r if the robot passed it
        (r too when FP* takes the hallway: no look)."""
        first = self.report.fp_star_first
        return self.position if self.world.passed(self.position, first) else first

    def at_or_past(self, point: Point) -> bool:
        """Whether the robot stands at ``point`` or has gone past it."""
        return at_or_past(self.world, self.position, point)


def assess(
    report: CycleReport[Point],
    position: Point,
    world: WorldModel[Point],
    *,
    regret: float = 0.0,
    came_from: Point | None = None,
) -> CycleView[Point]:
    """Size up a report for a robot at ``position`` (the quantities of sections 5 and 8).

    ``regret`` [m] is the consistency criterion's allowance: target_min is the farthest point
    that costs no member of S more than that in extra path (0: the strict criterion;
    :meth:`~pacexec._model.space.WorldModel.consistent_target`), and D_to_min the way to it.
    ``came_from`` is where the robot's last move began (None: it has not moved), kept in the
    view."""
    v_max = world.v_max
    hallway = report.fp_star_hallway
    # S: the FSS and FP*; FP*'s first step is a look at its point, or the hallway's direction
    points = report.fss if hallway else (*report.fss, report.fp_star_first)
    target_min = world.consistent_target(
        position, points, report.p_star, hallway=hallway, regret=regret
    )
    d_to_min = world.distance(position, target_min)
    d_all = v_max * report.c_exp_next
    penalty = max(d_all - d_to_min, 0.0) / v_max
    fss = report.fss
    settled = not fss or (
        not hallway and len(fss) == 1 and world.same_point(fss[0], report.fp_star_first)
    )
    return CycleView(
        report=report,
        position=position,
        world=world,
        target_min=target_min,
        d_to_min=d_to_min,
        d_all=d_all,
        penalty=penalty,
        settled=settled,
        came_from=came_from,
    )


@dataclass(frozen=True, slots=True)
class Verdict:
    """A commitment criterion's answer; ``case`` names the rule that decided (for the trace)."""

    commit: bool
    case: str


class Consistency(Protocol):
    """Where the robot heads during the next cycle; ``None`` means stand still."""

    def __call__(self, view: CycleView[Any], /) -> Any | None:
        """Return the point to head for during the next cycle, or None to stand still."""
        ...


class Commitment(Protocol):
    """Whether to stop refining and execute FP* now."""

    def __call__(self, view: CycleView[Any], /) -> Verdict:
        """Return whether to commit now, and the name of the rule that decided."""
        ...


def _settled_or_exhausted(view: CycleView[Any]) -> Verdict | None:
    if view.settled:
        return Verdict(True, "commit-at-once")
    if view.report.exhausted:
        return Verdict(True, "exhausted")
    return None


def paper_commitment(view: CycleView[Any]) -> Verdict:
    """Section 5: case 1 (D_all <= D_to_min), 2-a (min C_new + penalty <= C_FP*), else 2-b."""
    if (early := _settled_or_exhausted(view)) is not None:
        return early
    if view.d_all <= view.d_to_min:
        return Verdict(False, "1")
    if view.report.min_c_new + view.penalty <= view.report.c_fp_star:
        return Verdict(False, "2-a")
    return Verdict(True, "2-b")


def sequential_commitment(view: CycleView[Any]) -> Verdict:
    """Refine while min C_new + C_exp < C_FP* (the gain beats the next step's time)."""
    if (early := _settled_or_exhausted(view)) is not None:
        return early
    report = view.report
    if report.min_c_new + report.c_exp_next < report.c_fp_star:
        return Verdict(False, "refine")
    return Verdict(True, "commit")


def free_commitment(view: CycleView[Any]) -> Verdict:
    """Planning costs nothing: refine until settled or exhausted (the oracle)."""
    if (early := _settled_or_exhausted(view)) is not None:
        return early
    return Verdict(False, "free")


def towards_target_min(view: CycleView[Point]) -> Point | None:
    """The paper's consistency criterion: head for target_min (stop there if it is reached)."""
    return view.target_min


def stand_still(view: CycleView[Any]) -> None:
    """The sequential baseline: the robot does not move while it plans."""
    return


def towards_p_star(view: CycleView[Point]) -> Point | None:
    """Naive interleaving: head for p*'s first observation point, whatever lies before it.

    This ignores the consistency criterion: the robot may pass other FSS points and FP*'s
    first observation point (the planner drops what is behind the robot). It stops at p* if it
    gets there, and it never turns back: when p* is behind it (or the FSS is empty) it stands.
    If it has passed FP*'s first point when it commits, it observes where it stands.
    """
    p_star = view.report.p_star
    if p_star is None or view.world.passed(view.position, p_star):
        return None
    return p_star


# -- hiding planning behind acting (docs/model.md, section 7) ---------------------------------


def hiding_commitment(view: CycleView[Any]) -> Verdict:
    """The paper's criterion, made safe for the partial reports of sliced cycles.

    A complete report (``pending == 0``) goes to :func:`paper_commitment`. So does a partial
    report of a sliced refinement cycle (cycle >= 1), with the rest of the cycle as the next
    step: every candidate has a C_new there, so the paper's cases read as they do between
    cycles, at a finer grain (``refine-1`` / ``refine-2-a`` / ``refine-2-b``): keep refining
    while the robot can drive meanwhile, or while what the rest may gain beats the time the
    robot would stand for it; else commit to FP* now.

    A partial report of a sliced cycle 0: commit at once if settled; otherwise never commit
    while the robot can still advance (``slice-move``) or while FP* is not bracketed
    (``slice-search``: an unevaluated neighbour may be cheaper); with the robot blocked and FP*
    bracketed apply 2-a / 2-b with C_exp = the rest of cycle 0 (``slice-2-a`` /
    ``slice-2-b``), min C_new being over the evaluated FSS members (the unevaluated ones are
    the far side of a unimodal C_temp).

    The robot **advances** only while the consistency criterion lets it drive through the next
    slice, D_to_min >= v_max x the report's ``cycle_time`` (the next slice taken to last as
    long as this one). A shorter motion is read as the robot blocked: otherwise a criterion
    that offers hops of a few centimetres late in cycle 0 (expected gain on a line, towards
    the weighted median of the members) keeps cycle 0 from ever committing while the robot
    in fact stands in small pieces (benchmarks/RESULTS.md, "Expected gain in the default
    world": the commitment variant, measured before it became this rule).
    """
    report = view.report
    if report.pending == 0:
        return paper_commitment(view)
    if view.settled:
        return Verdict(True, "commit-at-once")
    if report.cycle > 0:
        verdict = paper_commitment(view)
        return Verdict(verdict.commit, f"refine-{verdict.case}")
    if not view.world.same_point(view.position, view.target_min) and (
        view.d_to_min >= view.v_max * report.cycle_time
    ):
        return Verdict(False, "slice-move")
    if not report.fp_star_bracketed:
        return Verdict(False, "slice-search")
    if report.min_c_new + view.penalty <= report.c_fp_star:
        return Verdict(False, "slice-2-a")
    return Verdict(True, "slice-2-b")


def _goodwin_acts(view: CycleView[Any]) -> bool:
    """Goodwin (1994): is planning while executing FP*'s action the faster improvement?

    Pure planning (standing) improves the expected cost at the rate
    g = (C_FP* - min C_new) / C_exp per second. Executing FP*'s first action (driving to its
    observation point) while planning gains 1 s of progress a second, plus g if p* stays
    ahead of where the robot gets during the next cycle (min(D_all, distance to FP*'s point)),
    else nothing (assume the best hope is lost once passed). So act when p* stays ahead or
    g < 1. At FP*'s point the action is the observation, which ends planning: act iff g < 1.
    """
    report, world = view.report, view.world
    gain = max(report.c_fp_star - report.min_c_new, 0.0)
    rate = gain / report.c_exp_next if report.c_exp_next > 0 else 0.0
    if view.at_or_past(report.fp_star_first):
        return rate < 1.0
    to_fp = world.distance(view.position, report.fp_star_first)
    drive = min(view.d_all, to_fp)
    p_star = report.p_star
    stays_ahead = p_star is not None and not world.passed(
        world.along(view.position, report.fp_star_first, drive, to_fp), p_star
    )
    return stays_ahead or rate < 1.0


def goodwin_commitment(view: CycleView[Any]) -> Verdict:
    """A Goodwin-style baseline (:func:`_goodwin_acts`).

    When standing to think improves faster (g >= 1 and p* would be passed): stand and refine.
    Otherwise act: drive to FP*'s point while refining if the next cycle ends before the
    robot gets there, else commit now (a cycle that ends after the action is useless to it);
    at FP*'s point, observe (commit). Settled or exhausted: commit. It may pass FSS points
    (the planner drops what is behind the robot)."""
    if (early := _settled_or_exhausted(view)) is not None:
        return early
    acts = _goodwin_acts(view)
    first = view.report.fp_star_first
    if view.at_or_past(first):
        return Verdict(True, "goodwin-observe") if acts else Verdict(False, "goodwin-plan")
    if not acts:
        return Verdict(False, "goodwin-plan")
    if view.report.c_exp_next * view.v_max > view.world.distance(view.position, first):
        # the next cycle would end after the action: its result comes too late to use
        return Verdict(True, "goodwin-commit")
    return Verdict(False, "goodwin-act")


def towards_fp_star_goodwin(view: CycleView[Point]) -> Point | None:
    """Goodwin's consistency: head for FP*'s first point when acting, else stand still."""
    if not _goodwin_acts(view):
        return None
    return view.observation_point
