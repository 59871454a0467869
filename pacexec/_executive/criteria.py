"""The situation at the end of a cycle and the two criteria that decide on it (model page §5).

:func:`assess` turns a :class:`~pacexec.CycleReport` and the robot's position into a
:class:`CycleView`; a **commitment** criterion answers "stop refining now?" with a
:class:`Verdict`, a **consistency** criterion answers "where to head during the next cycle?".
Both are plain callables, so a user can bring their own.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from .._model.world import POSITION_TOLERANCE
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
class CycleView:
    """What a criterion sees at the end of a cycle, with the robot at ``position``.

    Distances are in metres, times in seconds; see section 5 of the model page.
    """

    report: CycleReport
    position: float
    """The robot position r when the report was read."""
    v_max: float
    target_min: float
    """The nearest of the FSS points and FP*'s first observation point that is not behind r."""
    d_to_min: float
    """target_min - r (>= 0)."""
    d_all: float
    """v_max * C_exp of the next cycle: how far the robot could drive while it runs."""
    penalty: float
    """(D_all - D_to_min) / v_max when positive, else 0: the time the robot would stand."""
    settled: bool
    """The FSS is empty or holds only FP*'s first observation point: nothing left to decide."""

    @property
    def observation_point(self) -> float:
        """Where committing now would observe: FP*'s first point, or r if the robot passed it."""
        return max(self.report.fp_star_first, self.position)


def assess(report: CycleReport, position: float, v_max: float) -> CycleView:
    """Size up a report for a robot at ``position`` (the quantities of section 5)."""
    points = (*report.fss, report.fp_star_first)
    ahead = [p for p in points if p >= position - POSITION_TOLERANCE]
    # Nothing ahead can only happen to a strategy that drove past FP*'s first point (naive);
    # then the robot is its own nearest point and must not move on.
    target_min = max(min(ahead), position) if ahead else position
    d_to_min = target_min - position
    d_all = v_max * report.c_exp_next
    penalty = max(d_all - d_to_min, 0.0) / v_max
    fss = report.fss
    settled = not fss or (
        len(fss) == 1 and abs(fss[0] - report.fp_star_first) <= POSITION_TOLERANCE
    )
    return CycleView(
        report=report,
        position=position,
        v_max=v_max,
        target_min=target_min,
        d_to_min=d_to_min,
        d_all=d_all,
        penalty=penalty,
        settled=settled,
    )


@dataclass(frozen=True, slots=True)
class Verdict:
    """A commitment criterion's answer; ``case`` names the rule that decided (for the trace)."""

    commit: bool
    case: str


class Consistency(Protocol):
    """Where the robot heads during the next cycle; ``None`` means stand still."""

    def __call__(self, view: CycleView, /) -> float | None:
        """Return the point to head for during the next cycle, or None to stand still."""
        ...


class Commitment(Protocol):
    """Whether to stop refining and execute FP* now."""

    def __call__(self, view: CycleView, /) -> Verdict:
        """Return whether to commit now, and the name of the rule that decided."""
        ...


def _settled_or_exhausted(view: CycleView) -> Verdict | None:
    if view.settled:
        return Verdict(True, "commit-at-once")
    if view.report.exhausted:
        return Verdict(True, "exhausted")
    return None


def paper_commitment(view: CycleView) -> Verdict:
    """Section 5: case 1 (D_all <= D_to_min), 2-a (min C_new + penalty <= C_FP*), else 2-b."""
    if (early := _settled_or_exhausted(view)) is not None:
        return early
    if view.d_all <= view.d_to_min:
        return Verdict(False, "1")
    if view.report.min_c_new + view.penalty <= view.report.c_fp_star:
        return Verdict(False, "2-a")
    return Verdict(True, "2-b")


def sequential_commitment(view: CycleView) -> Verdict:
    """Refine while min C_new + C_exp < C_FP* (the gain beats the next step's time)."""
    if (early := _settled_or_exhausted(view)) is not None:
        return early
    report = view.report
    if report.min_c_new + report.c_exp_next < report.c_fp_star:
        return Verdict(False, "refine")
    return Verdict(True, "commit")


def free_commitment(view: CycleView) -> Verdict:
    """Planning costs nothing: refine until settled or exhausted (the oracle)."""
    if (early := _settled_or_exhausted(view)) is not None:
        return early
    return Verdict(False, "free")


def towards_target_min(view: CycleView) -> float | None:
    """The paper's consistency criterion: head for target_min (stop there if it is reached)."""
    return view.target_min


def stand_still(view: CycleView) -> float | None:
    """The sequential baseline: the robot does not move while it plans."""
    return None


def towards_p_star(view: CycleView) -> float | None:
    """Naive interleaving: head for p*'s first observation point, whatever lies before it.

    This ignores the consistency criterion: the robot may pass other FSS points and FP*'s
    first observation point (the planner drops what is behind the robot). It stops at p* if it
    gets there, and it never turns back: when p* is behind it (or the FSS is empty) it stands.
    If it has passed FP*'s first point when it commits, it observes where it stands.
    """
    p_star = view.report.p_star
    if p_star is None or p_star < view.position - POSITION_TOLERANCE:
        return None
    return p_star


# -- hiding planning behind acting (model page, section 7) ---------------------------------


def hiding_commitment(view: CycleView) -> Verdict:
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
    """
    report = view.report
    if report.pending == 0:
        return paper_commitment(view)
    if view.settled:
        return Verdict(True, "commit-at-once")
    if report.cycle > 0:
        verdict = paper_commitment(view)
        return Verdict(verdict.commit, f"refine-{verdict.case}")
    if view.d_to_min > POSITION_TOLERANCE:
        return Verdict(False, "slice-move")
    if not report.fp_star_bracketed:
        return Verdict(False, "slice-search")
    if report.min_c_new + view.penalty <= report.c_fp_star:
        return Verdict(False, "slice-2-a")
    return Verdict(True, "slice-2-b")


def _goodwin_acts(view: CycleView) -> bool:
    """Goodwin (1994): is planning while executing FP*'s action the faster improvement?

    Pure planning (standing) improves the expected cost at the rate
    g = (C_FP* - min C_new) / C_exp per second. Executing FP*'s first action (driving to its
    observation point) while planning gains 1 s of progress a second, plus g if p* stays
    ahead of where the robot gets during the next cycle (min(D_all, distance to FP*'s point)),
    else nothing (assume the best hope is lost once passed). So act when p* stays ahead or
    g < 1. At FP*'s point the action is the observation, which ends planning: act iff g < 1.
    """
    report = view.report
    gain = max(report.c_fp_star - report.min_c_new, 0.0)
    rate = gain / report.c_exp_next if report.c_exp_next > 0 else 0.0
    to_fp = report.fp_star_first - view.position
    if to_fp <= POSITION_TOLERANCE:
        return rate < 1.0
    drive = min(view.d_all, to_fp)
    p_star = report.p_star
    return (
        p_star is not None and p_star >= view.position + drive - POSITION_TOLERANCE
    ) or rate < 1.0


def goodwin_commitment(view: CycleView) -> Verdict:
    """A Goodwin-style baseline (:func:`_goodwin_acts`).

    When standing to think improves faster (g >= 1 and p* would be passed): stand and refine.
    Otherwise act: drive to FP*'s point while refining if the next cycle ends before the
    robot gets there, else commit now (a cycle that ends after the action is useless to it);
    at FP*'s point, observe (commit). Settled or exhausted: commit. It may pass FSS points
    (the planner drops what is behind the robot)."""
    if (early := _settled_or_exhausted(view)) is not None:
        return early
    acts = _goodwin_acts(view)
    to_fp = view.report.fp_star_first - view.position
    if to_fp <= POSITION_TOLERANCE:
        return Verdict(True, "goodwin-observe") if acts else Verdict(False, "goodwin-plan")
    if not acts:
        return Verdict(False, "goodwin-plan")
    if view.report.c_exp_next * view.v_max > to_fp:
        # the next cycle would end after the action: its result comes too late to use
        return Verdict(True, "goodwin-commit")
    return Verdict(False, "goodwin-act")


def towards_fp_star_goodwin(view: CycleView) -> float | None:
    """Goodwin's consistency: head for FP*'s first point when acting, else stand still."""
    if not _goodwin_acts(view):
        return None
    return max(view.report.fp_star_first, view.position)
