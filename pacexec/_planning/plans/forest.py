"""Plan trees of docs/model.md, section 2: feasible plans, K-bin expansion, C_temp, vectorised.

Pure numpy/scipy, no asyncio. A :class:`PlanForest` holds the plan trees of every candidate
first observation point of one planning episode as flat arrays, and expands a whole frontier of
open nodes at once, broadcasting over (nodes x bins x actions x inner bins).

The quantities
--------------
An **open node** is the unknown outcome of an observation at grid point x made from a belief
N(mu, sigma^2) (its *prior*). The measurement z that leads to it lies in the unknown interval
[z_lo, z_hi]; the posterior standard deviation s1 does not depend on z. With u the standardised
predictive measurement, u = (z - mu) / sqrt(sigma^2 + s(x)^2) ~ N(0, 1), the standardised margin
of the posterior is y = (mu1 - W) / s1 = d + u / r with d = (mu - W) / s1 and r = s(x) / sigma,
and the unknown interval is exactly y in [-k, k]. Its **K equal-width bins** in z are therefore
the K equal-width bins of [-k, k] in y, whatever the node; the bin probabilities come from the
standard normal restricted to the interval, and a bin's state is the posterior at the bin's
conditional mean of z (a truncated normal's mean, in closed form).

- ``F(node)`` = F(x, p_bar) with p_bar = sum_j w_j p(b_j): the bins' weighted sum of the
  feasible plan, through the very bins its expansion uses (F is linear in p).
- Expansion: each bin state b_j evaluates every next observation point of x (the world's
  candidate tables, :mod:`pacexec._model.candidates`: on the corridor the grid points in
  [x, x*], on a map every noisy candidate). Observing at x' < x* from b_j costs
  d(x, x')/v + t_obs + p_pass pass(x') + p_imp detour(x') + p_unknown F(child), the child
  being the new open node; x' = x is a
  **look again in place** (no travel, a new independent measurement with the same noise
  s(x), docs/model.md section 2); observing at x* costs F(x, b_j). One such (bin x action) pair
  is one *evaluation*; expanding a node at x costs K * (its next points + 1) evaluations
  (on the corridor's grid, at index i, K * (n_grid - i)).
- C_temp of a candidate is its expected cost with F at every open node and every bin state
  following its current choice; it is recomputed by backing costs up the tree after each
  expansion (below).

Revisable choices below the root
--------------------------------
A bin state is an OR node, and the rule is the root's (docs/model.md, section 3) applied to
every OR node, AO*-style:

- At its expansion a state keeps the best point (its **choice**) and every other point a
  whose predicted refined cost can still beat the best: with q_a its one-step cost, punk_a
  the probability of a's unknown outcome and dC_a the predicted one-step improvement of that
  outcome's open node, keep a while reach(state) x (best - (q_a - punk_a dC_a)) > g, with
  g = ``min_gain`` x F(root): C_new < C_best, weighted by how likely the state is, so that
  negligible states do not grow the tree (g is a fraction of the episode's feasible plan, so
  that a world scaled in time behaves alike). Kept points are the state's **live
  alternatives**; x* is always available.
- Every refinement step expands the open nodes under live alternatives in lockstep with the
  plan (so alternatives are compared at equal depth, as the root's FSS candidates are).
- After each step costs are **backed up** bottom-up: q_a = const_a + punk_a cost(child_a),
  value(state) = min(F(x, b), q_a over live a), cost(node) = sum_j w_j value_j. The choice is
  the argmin, so it changes whenever a refined alternative overtakes it (revision). The
  predicted improvement is backed up too: dC(state) = value - min(F, q_a - punk_a dC_a over
  live a), dC(node) = sum_j w_j dC(state_j); an alternative that no longer passes the test
  above (with its backed-up dC) dies for good, with its subtree (never expanded again).
- A candidate's dC (:meth:`PlanForest.predicted_improvement`) is punk x dC of its root node:
  the plan's open nodes' reach x prediction plus what its alternatives may gain.

Why this rule: the root's FSS is the paper's device, and the gap it left is exactly the
states' one-shot choice against the child's F, which favours points near x* (where F is
already accurate). Keeping the alternatives that the predictor says can still win, and
refining them as far as the plan, removes that bias without enumerating the full expectimax
tree; min_gain (default :data:`DEFAULT_MIN_GAIN`, about 1e-4 s on the default worlds) bounds
the work spent on unlikely states. A guard on memory: a forest never holds much more than
``max_nodes`` nodes (a step expands its nodes in chunks of about 1M evaluations; a chunk keeps
only as many new alternatives as the limit leaves room for, best reach x gain first; once the
limit is reached nothing more is expanded and the open nodes keep F). The default worlds stay
below it (at most ~310k nodes, p 0.1, 21 points); large grids with many bins meet it (101
points, K = 16).

Known limit: an alternative dies once its predicted *one-step* improvement cannot beat the
best, so plans that pay off only after long chains of looks (cheap, precise looks: t_obs 1 s,
or vision a = 0.005) are still found short of the optimum (+0.7 % and +2.5 % in
``benchmarks/exhaustion.py``); the paper's FSS criterion has the same myopia at the root.
``safe_kill=True`` puts a lower bound of what the alternative can still become in place of
the prediction (its child's cost with the gate's truth known at its point, p pass(x') + (1 - p)
detour(x'), :func:`.kernel.informed_cost`): nothing that could still win dies. It keeps far more
alternatives, lockstep refinement grows each as deep as the plan, and within the node guard
it ends shallower, no nearer the optimum (benchmarks/safe_kill.py); so it is not the default.
Revision never raises a cost: each q only falls (its child's cost only falls), the chosen
alternative is always live, and a node's cost is min(previous, backed-up) so rounding cannot
raise it either. Everything is vectorised per tree level (levels = refinement depth);
bookkeeping visits only nodes under live alternatives of the refined candidates.

Choices made where docs/model.md leaves room
---------------------------------------------
- Ties: a bin state keeps x* (the feasible plan) unless another point is strictly cheaper;
  among other points the nearest (smallest x') wins a tie.
- The improvement of an expansion (recorded for learning) is sum_j w_j (F(x, b_j) - best_j)
  with best_j the best one-step cost, a sum of non-negative terms.
- Open nodes reached with probability below ``min_reach`` count as closed: they keep F and are
  never expanded (nor predicted, nor charged); their reach is the probability of their path
  with every alternative on it chosen.
- The predictor was learned in seconds on worlds whose corridor (x* - x0) / v_max takes about
  20 s (the default world's); the forest queries it in those units (dC_ub divided, the
  prediction multiplied by the world's corridor time / 20 s), so that a world scaled in time
  is refined alike (the shipped tiny scenario, the default world with every time / 20, took
  400k nodes and 2 s an episode without this, 3k nodes and milliseconds with it, exactly the
  default world's plan; for worlds with the default corridor time it changes nothing).
- Predictions are clipped to [0, dC_ub]. With ``UpperBoundPredictor(0.0)`` (dC = 0) no
  alternative is ever kept: the greedy trees of earlier versions (plus looks in place).
- The feature sigma^2 of a node is s1^2, the variance of the belief the node holds after its
  observation (the same for all its bins); its p(b) is p_bar.
- Costs count from the episode's origin (the robot's position when the episode began).
- ``min_gain`` and ``max_nodes`` are keyword arguments of :class:`PlanForest`, not
  :class:`~pacexec._planning.settings.PlannerSettings` fields: they tune the tree rule, not
  the model of the planner a scenario describes; ``min_reach`` comes from the settings.

Where the code lives
--------------------
This module keeps :class:`PlanForest` (the bookkeeping of one episode) and the rule above; it
delegates to :mod:`.tree` (the public tree and its export), :mod:`.kernel` (world
tables, the bin split, the one-step evaluation), :mod:`.rows` (the growable row buffers),
:mod:`.expand` (one chunk of an expansion) and :mod:`.backup` (the backup and
revision), and re-exports the public names.

dC_ub bounds an expansion's improvement only as long as observing takes time: the model pays
a classification's outcome (a wrong "passable" still pays pass), so with t_obs near 0 a plan
can cost less than perfect information (measured: 0.12 s above dC_ub at t_obs = 0).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Generic

import numpy as np
from numpy.typing import NDArray

from ..._model.candidates import PlanningWorld
from ..._model.space import Point
from ..._model.world import Belief, World, check_belief, prob_passable
from ..predictor import ImprovementPredictor, UpperBoundPredictor
from ..settings import PlannerSettings
from .backup import backup_trees
from .expand import expand_chunk, prediction_bound
from .kernel import Tables, dc_upper_bound, root_nodes
from .rows import AltRows, StateRows, empty_rows, root_rows
from .tree import Plan, PlanBin, PlanHallway, PlanObservation, PlanUnknown, export_plan

__all__ = [
    "DEFAULT_MAX_NODES",
    "DEFAULT_MIN_GAIN",
    "ExpansionRecord",
    "Plan",
    "PlanBin",
    "PlanForest",
    "PlanHallway",
    "PlanObservation",
    "PlanUnknown",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
BoolArray = NDArray[np.bool_]

#: Default of ``min_gain``: alternatives whose reach-weighted predicted gain is smaller than
#: this fraction of the root's feasible plan F are not refined.
DEFAULT_MIN_GAIN = 1e-6
#: Evaluations per chunk of one expansion step (bounds its temporary arrays).
_EXPAND_EVALUATIONS = 1 << 20
#: The default corridor's time unit (x* - x0) / v_max [s]: the unit of the learning grid, in
#: which the forest queries the predictor (the shipped data set was learned on corridors).
_REFERENCE_TIME_UNIT = World().candidate_space(PlannerSettings().n_grid).time_unit
#: Default of ``max_nodes``: a forest that holds this many nodes expands no more.
DEFAULT_MAX_NODES = 400_000


@dataclass(frozen=True, slots=True)
class ExpansionRecord:
    """What one expansion step learned about each node it expanded (one row per node)."""

    cand: IntArray
    """Candidate index of the node."""
    reach: FloatArray
    """Probability of reaching the node."""
    dc_ub: FloatArray
    """Upper bound of the node's improvement (perfect information at no cost)."""
    sigma2: FloatArray
    """Variance s1^2 of the node's belief."""
    p: FloatArray
    """p(b) of the node (p_bar of its bins)."""
    improvement: FloatArray
    """Actual one-step improvement F(node) - sum_j w_j (best one-step cost of bin j), >= 0."""
    evaluations: int
    """(bin x action) evaluations the step performed."""


class PlanForest(Generic[Point]):
    """The plan trees of every candidate first observation point of one episode.

    Candidates are the world's candidate points an episode from ``origin`` may look at first
    (:meth:`~pacexec._model.candidates.CandidateSpace.first_looks`: on the corridor the grid
    points at or ahead of it); candidate ``c`` observes first at ``cand_x[c]``. The last
    candidate is always x*, whose plan is the root's feasible plan (no open node).
    :attr:`c_temp` holds every candidate's current C_temp counted from ``origin``;
    :meth:`expand` refines the chosen candidates by one step.

    ``predictor`` predicts the one-step improvement of open nodes; it decides which
    alternatives of a bin state are kept and refined, together with ``min_gain`` (a fraction of
    the root's F) and ``max_nodes`` (see the
    module docstring); the planner passes its own. The default, ``UpperBoundPredictor(0.0)``
    (dC = 0), keeps no alternative: greedy trees, every state's best point chosen once (the
    learning phase's trees, which need no learned predictor). ``archive=False`` only forbids
    :meth:`plan` (the tree itself is always kept: revision needs it). ``safe_kill`` lets
    alternatives die only on a lower bound of their cost (the module docstring's known limit).
    """

    def __init__(
        self,
        world: PlanningWorld[Point],
        origin: Point,
        belief: Belief,
        *,
        settings: PlannerSettings | None = None,
        archive: bool = True,
        predictor: ImprovementPredictor | None = None,
        min_gain: float = DEFAULT_MIN_GAIN,
        max_nodes: int = DEFAULT_MAX_NODES,
        safe_kill: bool = False,
    ) -> None:
        settings = PlannerSettings() if settings is None else settings
        check_belief(belief)
        space = world.candidate_space(settings.n_grid)
        point = space.origin_point(origin, "origin")
        self.world = world
        self.settings = settings
        self.origin: Point = point
        self.belief = belief
        self.min_reach = settings.min_reach
        #: An alternative is refined only while reach x its predicted gain exceeds this
        #: fraction of F(root).
        self.min_gain = float(min_gain)
        #: A guard on memory: once the forest holds this many nodes it expands no more.
        self.max_nodes = int(max_nodes)
        #: Alternatives die only when a lower bound of their cost cannot win (else: when their
        #: predicted one-step improvement cannot).
        self.safe_kill = bool(safe_kill)
        #: Predicts open nodes' one-step improvement for the alternatives' rule.
        self.predictor: ImprovementPredictor = (
            UpperBoundPredictor(0.0) if predictor is None else predictor
        )
        self._space = space
        self._t = Tables.of(world, space.tables, settings.n_bins)
        t = self._t
        #: Candidate index (of the world's candidates) of each first observation point.
        self.cand_index: IntArray = space.first_looks(point)
        #: Each candidate's first observation point.
        self.cand_x: FloatArray = t.points[self.cand_index]
        n_cand = self.cand_index.size
        #: Times each candidate has been expanded.
        self.depth: IntArray = np.zeros(n_cand, dtype=np.intp)
        self._archive = archive
        # the root's feasible plan, and every candidate's first observation
        p_root = float(prob_passable(world, belief.mu, belief.sigma))
        #: F of the root: move to x*, observe exactly, act [s from origin].
        self.f_root = float(t.feasible_from(space.exact_distance_from(point), np.asarray(p_root)))
        self._gain_floor = self.min_gain * self.f_root
        #: Time unit of this world against the default world's (corridor travel times): the
        #: forest queries the predictor in the default world's seconds.
        self._time_scale = space.time_unit / _REFERENCE_TIME_UNIT
        noisy = self.cand_index[:-1]
        sig, mu, r, s_post, d, split, p_bar, f_node = root_nodes(t, belief, noisy)
        c_temp = np.empty(n_cand)
        # drive to the first point, observe, act on a classified outcome (look_cost)
        look = (
            space.distances_from(point, noisy) / world.v_max
            + world.t_obs
            + split.p_pass * t.pass_[noisy]
            + split.p_imp * t.detour[noisy]
        )
        c_temp[:-1] = look + split.p_unknown * f_node
        c_temp[-1] = self.f_root
        #: C_temp of each candidate [s from origin].
        self.c_temp: FloatArray = c_temp
        # c_temp[c] = root_const[c] + root_punk[c] * cost(root node c), root node c = row c
        self._root_punk = split.p_unknown
        self._root_const = c_temp[:-1] - split.p_unknown * f_node
        reach = split.p_unknown
        pred = self._predict(noisy, f_node, p_bar, s_post, reach)
        self._nodes = root_rows(
            noisy, mu=mu, sigma=sig, s_post=s_post, d=d, r=r, reach=reach, f=f_node,
            p_bar=p_bar, pred=pred,
        )  # fmt: skip
        self._states = empty_rows(StateRows)
        self._alts = empty_rows(AltRows)
        #: Rows of the expandable open nodes (open, under live alternatives, reach >= min).
        self._open: IntArray = np.flatnonzero(reach >= self.min_reach)

    # -- bookkeeping ---------------------------------------------------------------------

    @property
    def node_count(self) -> int:
        """Nodes (open or expanded) in every tree of the forest."""
        return int(self._nodes.cand.size)

    @property
    def n_candidates(self) -> int:
        """Number of candidates (the last one is x*)."""
        return int(self.cand_index.size)

    def _mask(self, candidates: BoolArray | None) -> IntArray:
        """Rows of the expandable open nodes of ``candidates`` (all when None)."""
        if candidates is None:
            return self._open
        chosen = np.asarray(candidates, dtype=bool)
        if chosen.shape != (self.n_candidates,):
            raise ValueError(
                f"candidates must be a boolean mask of shape ({self.n_candidates},); "
                f"got shape {chosen.shape}"
            )
        rows: IntArray = self._open[chosen[self._nodes.cand[self._open]]]
        return rows

    def open_counts(self) -> IntArray:
        """Expandable open nodes of each candidate (reach >= min_reach, under live
        alternatives; the next :meth:`expand` expands all of them)."""
        cand = self._nodes.cand[self._open]
        return np.bincount(cand, minlength=self.n_candidates).astype(np.intp)

    def evaluations(self, candidates: BoolArray | None = None) -> int:
        """(bin x action) evaluations the next :meth:`expand` of ``candidates`` will perform."""
        xi = self._nodes.xi[self._mask(candidates)]
        return self._t.evaluations(xi)

    def frontier(
        self, candidates: BoolArray | None = None
    ) -> tuple[IntArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """The open nodes of ``candidates``' current plans: (cand, reach, dC_ub, sigma^2, p(b)).

        Only nodes of the plan as it stands (every alternative on the way chosen) are listed,
        so sum reach x improvement is the predicted improvement of the plan; the next
        :meth:`expand` also refines the live alternatives (:meth:`evaluations` counts them).
        """
        nodes = self._nodes
        rows = self._mask(candidates)
        sel = rows[nodes.in_sol[rows]]
        xi = nodes.xi[sel]
        dc_ub = dc_upper_bound(self._t, xi, nodes.f[sel], nodes.p_bar[sel])
        return nodes.cand[sel], nodes.reach[sel], dc_ub, nodes.s_post[sel] ** 2, nodes.p_bar[sel]

    def predicted_improvement(self, candidates: BoolArray | None = None) -> FloatArray:
        """dC of every candidate: the predicted improvement of its next refinement step.

        It is root reach x dC(root node), dC backed up as in the revision rule: the plan's
        open nodes' reach x predicted improvement, plus what live alternatives are predicted
        to gain over the current choices. 0 for candidates not in ``candidates``.
        """
        dc = np.zeros(self.n_candidates)
        n_root = self._root_const.size
        dc[:n_root] = self._root_punk * self._nodes.dcp[:n_root]
        if candidates is not None:
            dc[~np.asarray(candidates, dtype=bool)] = 0.0
        return dc

    def _predict(
        self, xi: IntArray, f: FloatArray, p_bar: FloatArray, s_post: FloatArray, reach: FloatArray
    ) -> FloatArray:
        """Predicted one-step improvement of new open nodes, in [0, dC_ub]; 0 when closed."""
        out = np.zeros(xi.size)
        ok = np.flatnonzero(reach >= self.min_reach)
        if ok.size:
            dc_ub = dc_upper_bound(self._t, xi[ok], f[ok], p_bar[ok])
            scale = self._time_scale
            pred = scale * np.asarray(
                self.predictor.predict(dc_ub / scale, s_post[ok] ** 2, p_bar[ok]),
                dtype=np.float64,
            )
            out[ok] = np.clip(np.nan_to_num(pred), 0.0, np.maximum(dc_ub, 0.0))
        return out

    # -- expansion -----------------------------------------------------------------------

    def expand(self, candidates: BoolArray | None = None) -> ExpansionRecord:
        """Expand every expandable open node of ``candidates`` (default all): one step.

        The nodes of the plans and of their live alternatives are expanded, every cost is
        backed up and every choice revised; C_temp and depth of those candidates are updated.
        Returns one row per expanded node.
        """
        t = self._t
        k_bins = t.k_bins
        sel = self._mask(candidates)
        if candidates is None:
            self.depth += 1
        else:
            self.depth[np.asarray(candidates, dtype=bool)] += 1
        if sel.size == 0:
            empty = np.empty(0)
            return ExpansionRecord(np.empty(0, dtype=np.intp), empty, empty, empty, empty, empty, 0)
        nodes = self._nodes
        xi_all = nodes.xi[sel]
        # nodes in chunks of about _EXPAND_EVALUATIONS evaluations each (bounded memory)
        work = np.cumsum(k_bins * (t.action_count[xi_all] + 1))
        cuts = [0]
        while cuts[-1] < sel.size:
            done = int(work[cuts[-1] - 1]) if cuts[-1] else 0
            nxt = int(np.searchsorted(work, done + _EXPAND_EVALUATIONS, side="right"))
            cuts.append(max(nxt, cuts[-1] + 1))
        parts: list[FloatArray] = [np.empty(0)]
        bound = prediction_bound(t, self.predictor, self._time_scale, self.min_reach)
        last = 0
        for lo, hi in itertools.pairwise(cuts):
            if nodes.cand.size >= self.max_nodes:  # the guard: the rest stays open (F)
                break
            parts.append(
                expand_chunk(
                    t,
                    nodes,
                    self._states,
                    self._alts,
                    sel[lo:hi],
                    predict=self._predict,
                    bound=None if self.safe_kill else bound,
                    safe_kill=self.safe_kill,
                    min_reach=self.min_reach,
                    gain_floor=self._gain_floor,
                    max_nodes=self.max_nodes,
                )
            )
            last = hi
        sel = sel[:last]
        xi_all = xi_all[:last]
        improvement = np.concatenate(parts)
        s_post_all = nodes.s_post[sel]
        record = ExpansionRecord(
            cand=nodes.cand[sel],
            reach=nodes.reach[sel],
            dc_ub=dc_upper_bound(t, xi_all, nodes.f[sel], nodes.p_bar[sel]),
            sigma2=s_post_all**2,
            p=nodes.p_bar[sel],
            improvement=improvement,
            evaluations=t.evaluations(xi_all),
        )
        self._backup(None if candidates is None else np.asarray(candidates, dtype=bool))
        return record

    # -- revision ------------------------------------------------------------------------

    def _backup(self, chosen: BoolArray | None) -> None:
        """Back costs up the ``chosen`` candidates' trees (:func:`.backup.backup_trees`),
        then C_temp (never above its previous value) and the expandable open nodes."""
        nodes = self._nodes
        backup_trees(
            nodes,
            self._states,
            self._alts,
            k_bins=self._t.k_bins,
            chosen=chosen,
            gain_floor=self._gain_floor,
            bounds=self._t if self.safe_kill else None,
        )
        c_new = self._root_const + self._root_punk * nodes.cost[: self._root_const.size]
        self.c_temp[:-1] = np.minimum(self.c_temp[:-1], c_new)
        self._open = np.flatnonzero(
            (nodes.state0 < 0) & nodes.active & (nodes.reach >= self.min_reach)
        )
        if nodes.cand.size >= self.max_nodes:
            self._open = self._open[:0]  # the guard: nothing is expanded any more

    # -- export --------------------------------------------------------------------------

    def plan(self, candidate: int) -> Plan[Point]:
        """The plan tree of ``candidate`` as it stands: every bin state follows its chosen
        next point; open nodes follow the feasible plan."""
        if not self._archive:
            raise RuntimeError("this forest keeps no archive (archive=False); it cannot export")
        if not 0 <= candidate < self.n_candidates:
            raise IndexError(f"candidate must lie in [0, {self.n_candidates}); got {candidate}")
        return export_plan(
            self._t,
            self._nodes,
            self._states,
            self._alts,
            k=self.world.k,
            candidate=candidate,
            xi=int(self.cand_index[candidate]),
            origin=self.origin,
            point=self._space.point,
            belief=self.belief,
            cost=float(self.c_temp[candidate]),
        )
