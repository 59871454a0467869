"""Consistency criteria that choose their own target: expected gain, clusters, stand (issue 19).

The paper's strict criterion and bounded regret (:func:`~pacexec.towards_target_min`,
``Strategy.regret``) head for the target_min that :func:`~pacexec.assess` computes. The
criteria here choose the target themselves, and the commitment criterion must see that choice:
D_to_min is "the distance the criterion lets the robot travel". So each is a
:class:`TargetCriterion`: :meth:`Strategy.assess <pacexec.Strategy.assess>` replaces the view's
target_min, D_to_min and penalty by the criterion's (:func:`retarget`) before the commitment
criterion reads it, and the executive then heads where the criterion said (the answer is kept
for the report it was given, so a criterion with memory is asked once a report).

All three work on the corridor too (its points are floats; nothing there is ever a cluster
apart, so :class:`Clusters` is bounded regret over the whole FSS). :class:`ExpectedGain` is
the ``hiding`` family's criterion (:mod:`pacexec._executive.strategies` says why); the others
are there to compare and to choose by name.

**Which candidate the planner will choose** (:func:`choice_weights`). The members are the FSS
points the planner has scored (a sliced cycle 0's unevaluated ones are left out: the coarse
pass evaluates the likely region first, and the rest is the far side of a unimodal C_temp),
each with its C_new, and FP*'s first point (or the hallway's end while FP* is the hallway) with
C_FP*. The weight of a member is the probability that it has the least final cost when each
final cost is its C_new plus independent Gumbel noise of scale s: the softmax
``exp(-(C - min C_new) / s)``, the closed form of that argmin (a Gaussian spread gives nearly
the same, without one). The planner's own prediction sets s: every member's C_new lies
between min C_new and C_FP*, the gap the planner still predicts it may close, and s is
``spread`` times that gap (0.5: a member at the FSS's edge is e^2, about 7 times, less likely
than p*). Chosen before any run, not tuned. A report without C_new (a planner that does not
give them) weighs p* alone. :class:`ExpectedGain` can add the view's penalty to every FSS
member's C_new (its ``refining``, off: measured, not adopted).
"""

from __future__ import annotations

import copy
import dataclasses
import math
from collections.abc import Sequence
from typing import Any, Self

import numpy as np
from numpy.typing import NDArray
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

from .criteria import CycleView

__all__ = [
    "Clusters",
    "ExpectedGain",
    "Stand",
    "TargetCriterion",
    "choice_weights",
    "retarget",
]

FloatArray = NDArray[np.float64]

#: A motion must gain more than this [m of expected progress] to be worth starting.
_GAIN_TOLERANCE = 1e-6


class TargetCriterion:
    """A consistency criterion that chooses its target and tells the commitment criterion.

    Subclasses implement :meth:`target`. Calling the criterion returns the target for the
    report of the view (asked once a report: the answer is kept until the next report). That
    memory is one mission's: the :class:`~pacexec.Executive` runs on its own :meth:`fresh`
    copy, so one criterion may sit in a strategy that many missions share.
    """

    _asked: tuple[object, Any] | None
    """The report (held, so that no later report can take its id) and the position last asked
    about."""
    _answer: Any | None

    def __init__(self) -> None:
        self.forget()  # a new criterion remembers nothing: the state forget() leaves

    def fresh(self) -> Self:
        """A copy with this criterion's settings and none of its memory."""
        twin = copy.copy(self)
        twin.forget()
        return twin

    def forget(self) -> None:
        """Drop what the criterion remembers of the reports it was asked about."""
        self._asked = None
        self._answer = None

    def target(self, view: CycleView[Any]) -> Any | None:
        """The point to head for during the next cycle, or None to stand."""
        raise NotImplementedError

    def __call__(self, view: CycleView[Any], /) -> Any | None:
        asked = self._asked
        if asked is None or asked[0] is not view.report or asked[1] != view.position:
            self._answer = self.target(view)
            self._asked = (view.report, view.position)
        return self._answer


def retarget(view: CycleView[Any], consistency: object) -> CycleView[Any]:
    """``view`` with target_min, D_to_min and the penalty of ``consistency``'s choice when it
    is a :class:`TargetCriterion` (standing: D_to_min 0); else ``view`` unchanged."""
    if not isinstance(consistency, TargetCriterion):
        return view
    chosen = consistency(view)
    target = view.position if chosen is None else chosen
    d_to = view.world.distance(view.position, target) if chosen is not None else 0.0
    return dataclasses.replace(
        view,
        target_min=target,
        d_to_min=d_to,
        penalty=max(view.d_all - d_to, 0.0) / view.v_max,
    )


def choice_weights(
    view: CycleView[Any],
    *,
    spread: float = 0.5,
    unscored: bool = False,
    refinement_cost: float = 0.0,
) -> tuple[list[Any], FloatArray]:
    """The members the planner may choose and how likely each is (the module docstring);
    with ``unscored`` the FSS members not scored yet too, with weight 0. ``refinement_cost``
    [s] is added to every FSS member's C_new: what reaching that refined plan costs beyond
    FP*'s."""
    report, world = view.report, view.world
    points: list[Any] = []
    costs: list[float] = []
    if len(report.c_new) == len(report.fss):
        for point, cost in zip(report.fss, report.c_new, strict=True):
            if unscored or math.isfinite(cost):
                points.append(point)
                costs.append(cost + refinement_cost)
    elif report.p_star is not None:
        points.append(report.p_star)
        costs.append(report.min_c_new + refinement_cost)
    first = world.destination("detour") if report.fp_star_hallway else report.fp_star_first
    if math.isfinite(report.c_fp_star):
        points.append(first)
        costs.append(report.c_fp_star)
    if not points:
        return [], np.zeros(0)
    c = np.asarray(costs, dtype=np.float64)
    scored = np.isfinite(c)
    if not np.any(scored):
        return points, np.zeros(len(points))
    least = float(np.min(c[scored]))
    gap = max(report.c_fp_star - least, 0.0) if math.isfinite(report.c_fp_star) else 0.0
    scale = max(spread * gap, 1e-9)
    w = np.where(scored, np.exp(-(np.where(scored, c, least) - least) / scale), 0.0)
    return points, w / np.sum(w)


#: The first step [m] along a motion that :func:`turns_round` looks at.
_STEP = 1e-3


def turns_round(
    view: CycleView[Any], targets: Sequence[Any], distances: FloatArray | None = None
) -> FloatArray:
    """1.0 for each of ``targets`` that turns the robot round to head for (by more than 90
    degrees from its heading, away from ``view.came_from``), else 0.0 (all 0 before it first
    moved). ``distances``: the path distances from the robot to ``targets``, if at hand.

    The first step s, a millimetre along the path to the target, turns the robot round when
    it takes it back towards where its last move began: d(s, came_from) < d(r, came_from) (to
    first order the change is |s - r| cos of the angle from the heading; path distances, so
    a map's walls count as they should). Every motion towards a target shares that step.
    """
    world, r, came_from = view.world, view.position, view.came_from
    out = np.zeros(len(targets))
    if came_from is None or not targets:
        return out
    behind = world.distance(came_from, r)
    if not behind > _STEP:
        return out
    if distances is None:
        distances = distance_matrix(world, [r], targets)[0]
    ahead = [k for k, total in enumerate(distances) if math.isfinite(total) and total > _STEP]
    if not ahead:
        return out
    steps = [world.along(r, targets[k], _STEP, float(distances[k])) for k in ahead]
    back = distance_matrix(world, [came_from], steps)[0]
    out[ahead] = (back < behind - 0.5 * _STEP).astype(np.float64)
    return out


def distance_matrix(world: Any, sources: Sequence[Any], targets: Sequence[Any]) -> FloatArray:
    """(N, M) path distances: the world's vectorised ``distances`` when it has one."""
    batch = getattr(world, "distances", None)
    if callable(batch):
        return np.asarray(batch(list(sources), list(targets)), dtype=np.float64)
    return np.asarray(
        [[world.distance(a, b) for b in targets] for a in sources], dtype=np.float64
    ).reshape(len(sources), len(targets))


class Stand(TargetCriterion):
    """No motion while planning: the sequential method's action with whatever commitment
    criterion the strategy pairs it with (D_to_min is 0, so the paper's case 1 never holds and
    case 2-a weighs the gain against standing through the whole next cycle)."""

    def target(self, view: CycleView[Any]) -> Any | None:
        return None


class ExpectedGain(TargetCriterion):
    """Head for the motion with the most expected progress towards where the robot will look.

    A motion to m, d(r, m) <= D_all, gains the drive it hides behind planning minus the extra
    path it costs the candidate finally chosen; with the weights w_c of
    :func:`choice_weights`, its expected gain is ``sum_c w_c (d(r, c) - d(m, c))`` metres
    (= d(r, m) - E[d(r, m) + d(m, c) - d(r, c)]: time saved minus expected extra path, times
    v_max). The motions tried: stand; the strict target_min, however far (it costs no
    candidate anything, so its whole way counts as gain); and, towards each of the
    ``directions`` likeliest members, the points 1/3, 2/3 and all of the way it could drive
    this cycle (min(D_all, d(r, c))). The best one is taken if it gains anything, else stand.
    While FP* is the hallway its member is weighed but not headed for: driving off along the
    hallway is committing to it, which the commitment criterion decides (the planner prices
    every look from the episode's origin, so heading away would make them dearer unseen).

    **Turning round** costs ``reversal`` metres of gain: a motion whose first step turns the
    robot by more than 90 degrees from its heading, back towards where its last move began
    (:attr:`CycleView.came_from <pacexec.CycleView.came_from>`; :func:`turns_round`), must
    gain that much more than standing. The default, 1 m, is
    what turning round costs a differential drive like IR-SIM's (pi at 1.5 rad/s, about 2.1 s,
    plus braking; 1 m at 0.5 m/s); the ideal robot turns for free, but a criterion that backs
    up for a few centimetres of expected gain flips between near-equal candidates (dithering:
    :attr:`MissionResult.heading_reversals <pacexec.MissionResult.heading_reversals>`), which
    no real robot should do. 0 turns it off.

    **A refined plan weighed with what it costs to reach** (``refining``, off by default). The
    planner reaches an FSS member's C_new only by refining on, while FP* is there now; the
    commitment criterion refines only while min C_new + the view's penalty stays below C_FP*.
    With ``refining`` each FSS member is weighed at C_new + penalty. Measured
    (benchmarks/RESULTS.md, "Expected gain priced the refinement: measured, not adopted") it is
    faster in the corridor worlds and on the office map (N = 500), but round the corner forced
    to look (N = 100) it is 4.2 s slower at p 0.1 and turns the robot round 3.0 times a mission
    at p 0.3: it heads for a far FP*, so the commitment keeps reading the robot as advancing,
    and it stops short when it passes p*. So it stays off until that interplay is fixed.

    **Short hops** (``hop``, off by default): a motion shorter than ``hop`` x v_max x the
    report's ``cycle_time`` (what the robot drives before the next report if the next step
    takes as long as this one) is not started; the robot stands. On a line the best point is
    the weighted median of the members, so late in a sliced first cycle the motion shrinks to
    hops of a few centimetres towards members still ahead. :func:`~pacexec.hiding_commitment`
    now reads such a hop as the robot blocked, which fixes the same loss without refusing the
    hop (benchmarks/RESULTS.md, "Expected gain in the default world": ``hop=1`` costs 0.26 s
    a mission on office, the commitment's rule nothing), so the hop rule stays off.
    """

    def __init__(
        self,
        *,
        spread: float = 0.5,
        directions: int = 6,
        reversal: float = 1.0,
        hop: float = 0.0,
        refining: bool = False,
    ) -> None:
        super().__init__()
        if not reversal >= 0.0:
            raise ValueError(f"reversal must be >= 0 metres; got {reversal!r}")
        if not (math.isfinite(hop) and hop >= 0.0):
            raise ValueError(f"hop must be a finite number >= 0 (reports); got {hop!r}")
        self.spread = spread
        self.directions = directions
        self.reversal = reversal
        self.hop = hop
        self.refining = refining

    def target(self, view: CycleView[Any]) -> Any | None:
        extra = view.penalty if self.refining else 0.0
        points, w = choice_weights(view, spread=self.spread, refinement_cost=extra)
        if not points:
            return None
        world, r = view.world, view.position
        directions = w.copy()
        if view.report.fp_star_hallway:
            # the hallway's member (the last) is weighed but never headed for: driving off
            # along it is the commitment's to decide, not motion that hides planning
            directions[-1] = -math.inf
        ranked = np.argsort(-directions, kind="stable")
        order = [int(i) for i in ranked if directions[i] > -math.inf][: self.directions]
        from_r = distance_matrix(world, [r], points)[0]
        motions: list[Any] = [view.target_min]
        heading: list[int] = [-1]  # the member each motion heads for (-1: the strict target)
        for i in order:
            total = float(from_r[i])
            if not math.isfinite(total) or total <= 0.0:
                continue
            reach = min(view.d_all, total)
            motions += [world.along(r, points[i], f * reach, total) for f in (1 / 3, 2 / 3, 1)]
            heading += [i, i, i]
        to = distance_matrix(world, motions, points)
        gains = np.where(np.isfinite(to), from_r[None, :] - to, -math.inf) @ w
        if self.reversal > 0.0:
            # a motion towards a member turns round as its path's first step does
            members = sorted(set(heading) - {-1})
            targets = [view.target_min, *(points[i] for i in members)]
            known = np.array([world.distance(r, view.target_min), *from_r[members]])
            turns = turns_round(view, targets, known)
            row = {i: k + 1 for k, i in enumerate(members)} | {-1: 0}
            gains -= self.reversal * turns[[row[i] for i in heading]]
        best = int(np.argmax(gains))
        if gains[best] <= _GAIN_TOLERANCE or world.same_point(motions[best], r):
            return None
        shortest = self.hop * view.v_max * view.report.cycle_time
        if shortest > 0.0 and world.distance(r, motions[best]) < shortest:
            return None  # a short hop: standing lets the commitment see the robot blocked
        return motions[best]


class Clusters(TargetCriterion):
    """Split the candidates by path distance; head for p*'s cluster when being wrong is cheap.

    The FSS and FP*'s first point fall into clusters: the connected parts of the graph
    joining two members whose path distance is at most ``link`` (1 m: two lattice spacings of
    the shipped maps); the members not scored yet belong to the FSS and shape its clusters,
    with weight 0 (:func:`choice_weights`). Within a cluster the robot may head for the
    bounded-regret target of its members
    (:meth:`~pacexec._model.space.WorldModel.consistent_target` with ``regret``; 0.5 m, one
    lattice spacing), towards p* when p* is in it; over all the members
    the same gives m_all. Heading for cluster K's target m_K rather than m_all lets the robot
    drive ``min(D_all, d(r, m_K)) - min(D_all, d(r, m_all))`` farther this cycle: the time it
    would otherwise stand. Its expected cost of being wrong is the extra path it costs every
    member outside K, weighted: ``sum_{c not in K} w_c (d(r, m_K) + d(m_K, c) - d(r, c))``. The
    robot heads for m_K when that cost is below the standing time, else for m_all (often r:
    it stands).

    **Hysteresis**: the cluster chosen is held while its anchor (its likeliest member when it
    was chosen) is still a member, until p*'s cluster is more likely by the factor
    ``1 + hysteresis`` (0.5); only then does the robot switch. The memory is per episode: a
    new episode (or mission) starts afresh. One instance serves one mission at a time.
    """

    _episode: tuple[int, Any, int, int] | None
    """The episode (and place in it) of the last report seen."""
    _anchor: Any | None
    """The likeliest member of the cluster held when it was chosen (None: none held)."""

    def __init__(
        self,
        *,
        link: float = 1.0,
        regret: float = 0.5,
        hysteresis: float = 0.5,
        spread: float = 0.5,
    ) -> None:
        super().__init__()
        self.link = link
        self.regret = regret
        self.hysteresis = hysteresis
        self.spread = spread

    def forget(self) -> None:
        super().forget()
        self._episode = None
        self._anchor = None

    def target(self, view: CycleView[Any]) -> Any | None:
        points, w = choice_weights(view, spread=self.spread, unscored=True)
        report, world, r = view.report, view.world, view.position
        self._forget_other_episodes(view)
        if not points or not np.any(w > 0.0):
            return None
        labels = self.clusters(world, points)
        star = self._star(view, points, w)
        chosen = self._held(labels, points, w, labels[star])
        inside = labels == chosen
        m_all = self._target_of(view, points, w, np.ones_like(inside))
        if bool(np.all(inside)):
            return None if world.same_point(m_all, r) else m_all
        m_k = self._target_of(view, points, w, inside)
        d = distance_matrix(world, [r, m_k], points)
        d_rk = world.distance(r, m_k)
        wrong = float(np.sum(w[~inside] * (d_rk + d[1, ~inside] - d[0, ~inside])))
        standing = min(view.d_all, d_rk) - min(view.d_all, world.distance(r, m_all))
        if report.fp_star_hallway and not inside[-1]:
            wrong = math.inf  # never drive off the hallway FP* for a look's cluster
        go = m_k if wrong < standing else m_all
        return None if world.same_point(go, r) else go

    def clusters(self, world: Any, points: Sequence[Any]) -> NDArray[np.intp]:
        """The cluster label of each point: single linkage by path distance at ``link``."""
        d = distance_matrix(world, points, points)
        near = np.isfinite(d) & (np.minimum(d, d.T) <= self.link)
        _, labels = connected_components(csr_matrix(near.astype(np.int8)), directed=False)
        return np.asarray(labels, dtype=np.intp)

    def _star(self, view: CycleView[Any], points: Sequence[Any], w: FloatArray) -> int:
        p_star = view.report.p_star
        for i, point in enumerate(points):
            if p_star is not None and view.world.same_point(point, p_star):
                return i
        return int(np.argmax(w))

    def _held(
        self, labels: NDArray[np.intp], points: Sequence[Any], w: FloatArray, star_label: int
    ) -> int:
        """The cluster to head for: the held one unless p*'s is clearly likelier."""
        weight = np.bincount(labels, weights=w)
        held = next((int(labels[i]) for i, p in enumerate(points) if p == self._anchor), None)
        if held is None or weight[star_label] > (1.0 + self.hysteresis) * weight[held]:
            held = star_label
            members = np.flatnonzero(labels == held)
            self._anchor = points[int(members[np.argmax(w[members])])]
        return held

    def _target_of(
        self,
        view: CycleView[Any],
        points: Sequence[Any],
        w: FloatArray,
        inside: NDArray[np.bool_],
    ) -> Any:
        chosen = [p for p, keep in zip(points, inside, strict=True) if keep]
        heaviest = chosen[int(np.argmax(w[inside]))]
        p_star = view.report.p_star
        towards = p_star if p_star is not None and p_star in chosen else heaviest
        # the hallway FP*'s member (the last) is its direction: the world's hallway rule
        hallway = view.report.fp_star_hallway and bool(inside[-1])
        if hallway:
            chosen = chosen[:-1]
            towards = None if towards == heaviest and heaviest not in chosen else towards
        return view.world.consistent_target(
            view.position, chosen, towards, hallway=hallway, regret=self.regret
        )

    def _forget_other_episodes(self, view: CycleView[Any]) -> None:
        report = view.report
        key = (report.episode, report.origin, report.cycle, -report.pending)
        last = self._episode
        if last is None or last[:2] != key[:2] or last[2:] > key[2:]:
            self._anchor = None
        self._episode = key
