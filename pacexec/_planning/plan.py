"""Plan trees of the model page, section 2: feasible plans, K-bin expansion, C_temp, vectorised.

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
- Expansion: each bin state b_j picks the best next observation point among the grid points in
  (x, x*]. Observing at x' < x* from b_j costs (x' - x)/v + t_obs + p_pass pass(x') +
  p_imp detour(x') + p_unknown F(child), the child being the new open node; observing at x*
  costs F(x, b_j). One such (bin x action) pair is one *evaluation*; expanding a node at grid
  index i costs K * (n_grid - 1 - i) evaluations.
- C_temp of a candidate is its expected cost with F at every open node; it is kept
  incrementally: an expansion lowers it by reach x (F(node) - cost after expansion).

Choices made where the model page leaves room
---------------------------------------------
- Ties: a bin state keeps x* (the feasible plan) unless another point is strictly cheaper;
  among other points the nearest (smallest x') wins a tie.
- The improvement of an expansion is sum_j w_j (F(x, b_j) - best_j), a sum of non-negative
  terms, so expansion never increases a cost even in floating point.
- Open nodes reached with probability below ``min_reach`` count as closed: they keep F and are
  never expanded (nor predicted, nor charged).
- The feature sigma^2 of a node is s1^2, the variance of the belief the node holds after its
  observation (the same for all its bins); its p(b) is p_bar.
- Costs count from the episode's origin (the robot's position when the episode began).

dC_ub bounds an expansion's improvement only as long as observing takes time: the model pays
a classification's outcome (a wrong "passable" still pays pass), so with t_obs near 0 a plan
can cost less than perfect information (measured: 0.12 s above dC_ub at t_obs = 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.special import ndtr

from .._model.world import (
    POSITION_TOLERANCE,
    Belief,
    World,
    check_belief,
    check_on_corridor,
    detour_cost,
    look_cost,
    pass_cost,
    prob_passable,
    vision_sigma,
)
from .settings import PlannerSettings

__all__ = [
    "ExpansionRecord",
    "Plan",
    "PlanBin",
    "PlanForest",
    "PlanObservation",
    "PlanUnknown",
    "expansion_evaluations",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
BoolArray = NDArray[np.bool_]

_INV_SQRT_2PI = 1.0 / math.sqrt(2.0 * math.pi)
#: Bin probabilities at or below this count as empty (their conditional mean is the midpoint).
_TINY = 1e-300
#: Target number of float64 elements per chunk of the expansion kernel (cache-sized blocks).
_CHUNK_ELEMENTS = 1 << 15


# -- the public plan tree ------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class PlanObservation:
    """An OR node: observe at ``x`` holding ``belief`` (the belief before this observation)."""

    x: float
    """Observation point [m]."""
    belief: Belief
    """Belief about the gate width just before observing."""
    unknown: PlanUnknown | None
    """The unknown outcome; None when it is impossible (``x`` = x*, an exact measurement)."""


@dataclass(frozen=True, slots=True)
class PlanUnknown:
    """The unknown outcome of an observation: open (the feasible plan) or expanded into bins."""

    z_lo: float
    """Lower end of the measurements that leave the state unknown [m]."""
    z_hi: float
    """Upper end [m]; the bins split [z_lo, z_hi] into equal widths."""
    reach: float
    """Probability of reaching this outcome from the root."""
    bins: tuple[PlanBin, ...] | None
    """The K bins in ascending z, or None for an open node (go to x*, observe exactly, act)."""


@dataclass(frozen=True, slots=True)
class PlanBin:
    """One bin of an expanded unknown outcome, and the observation chosen for its state."""

    probability: float
    """Probability of the bin given the unknown outcome."""
    belief: Belief
    """Posterior at the bin's conditional mean of z."""
    next: PlanObservation
    """The best next observation from this state (at x* it is the feasible plan)."""


@dataclass(frozen=True, slots=True)
class Plan:
    """A fully specified plan from ``origin``: its open nodes follow the feasible plan."""

    origin: float
    """Robot position [m] from which ``cost`` counts."""
    cost: float
    """Expected time [s] of the plan (C_temp: F at every open node)."""
    root: PlanObservation
    """The first observation, from the episode's belief."""


# -- world tables ------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Tables:
    """Per-grid-index constants of one world, so the kernel only gathers."""

    x: FloatArray
    noise: FloatArray  # s(x); 0 at x*
    pass_: FloatArray
    detour: FloatArray
    child_base: FloatArray  # F(x, p) = child_base + p * dpd
    dpd: float  # pass(x*) - detour(x*)
    y_edges: FloatArray  # K+1 edges of [-k, k]
    y_mid: FloatArray  # K midpoints
    half_dy: float
    n: int
    k_bins: int
    inv_v: float
    t_obs: float
    width: float

    @classmethod
    def of(cls, world: World, settings: PlannerSettings) -> _Tables:
        x = settings.grid(world)
        k_bins = settings.n_bins
        edges = np.linspace(-world.k, world.k, k_bins + 1)
        pass_star = float(pass_cost(world, world.x_star))
        det_star = float(detour_cost(world, world.x_star))
        base = (world.x_star - x) / world.v_max + world.t_obs + det_star
        return cls(
            x=x,
            noise=vision_sigma(world, x),
            pass_=pass_cost(world, x),
            detour=detour_cost(world, x),
            child_base=base,
            dpd=pass_star - det_star,
            y_edges=edges,
            y_mid=0.5 * (edges[1:] + edges[:-1]),
            half_dy=world.k / k_bins,
            n=settings.n_grid,
            k_bins=k_bins,
            inv_v=1.0 / world.v_max,
            t_obs=world.t_obs,
            width=world.robot_width,
        )

    def feasible(self, position: FloatArray | float, p: FloatArray) -> FloatArray:
        """F(position, p) for positions anywhere on [x0, x*]."""
        x_star = float(self.x[-1])
        return np.asarray(
            (x_star - np.asarray(position)) * self.inv_v + self.child_base[-1] + p * self.dpd,
            dtype=np.float64,
        )


def expansion_evaluations(settings: PlannerSettings, index: IntArray) -> int:
    """(bin x action) evaluations of expanding open nodes at grid indices ``index``."""
    return int(settings.n_bins * np.sum(settings.n_grid - 1 - np.asarray(index, dtype=np.intp)))


# -- the kernel ----------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Split:
    """Outcome probabilities and bins of observations, one row per (state, action)."""

    p_pass: FloatArray  # (M,)
    p_imp: FloatArray  # (M,)
    p_unknown: FloatArray  # (M,)
    mass: FloatArray  # (M, K): unconditional bin probabilities, summing to p_unknown
    y_bar: FloatArray  # (M, K): standardised posterior margin at each bin's conditional mean


def _split(tables: _Tables, d: FloatArray, r: FloatArray) -> _Split:
    """Split observations with margin ``d`` and noise ratio ``r`` (both (M,)) into K bins.

    u = r (y - d) ~ N(0, 1); the unknown interval is y in [-k, k]. The normal tail on the far
    side is mirrored (Phi(b) - Phi(a) = Phi(-a) - Phi(-b)) so that bin probabilities keep their
    relative precision, and phi(a) - phi(b) is formed as phi(|m| - h) (1 - exp(-2|m|h)) (m the
    bin's midpoint, h its half-width in u) so that narrow bins do not cancel.
    """
    rc = r[:, None]
    dc = d[:, None]
    e = np.subtract(tables.y_edges[None, :], dc)
    e *= rc  # (M, K+1) edges in u
    neg = d < 0.0
    sgn = np.where(neg, -1.0, 1.0)[:, None]
    g = np.multiply(e, sgn)
    ndtr(g, out=g)
    mass = np.subtract(g[:, 1:], g[:, :-1])
    mass *= sgn
    np.maximum(mass, 0.0, out=mass)
    g0 = g[:, 0]
    gk = g[:, -1]
    p_imp = np.where(neg, 1.0 - g0, g0)
    p_pass = np.where(neg, gk, 1.0 - gk)
    p_unknown = np.maximum((gk - g0) * sgn[:, 0], 0.0)
    # conditional means of u in each bin: (phi(a) - phi(b)) / (Phi(b) - Phi(a)), with
    # phi(m - h) - phi(m + h) = sign(m) phi(|m| - h) (1 - exp(-2 |m| h))
    m = np.add(e[:, :-1], e[:, 1:])
    m *= 0.5
    am = np.abs(m)
    lead = am - tables.half_dy * rc
    np.square(lead, out=lead)
    lead *= -0.5
    np.exp(lead, out=lead)
    am *= (-2.0 * tables.half_dy) * rc
    np.expm1(am, out=am)
    lead *= am
    lead *= -_INV_SQRT_2PI
    np.copysign(lead, m, out=lead)
    ok = mass > _TINY
    den = np.multiply(mass, rc)
    den[~ok] = 1.0
    lead /= den
    lead += dc
    y_bar = np.where(ok, lead, tables.y_mid[None, :])
    np.maximum(y_bar, tables.y_edges[:-1], out=y_bar)
    np.minimum(y_bar, tables.y_edges[1:], out=y_bar)
    return _Split(p_pass, p_imp, p_unknown, mass, y_bar)


def _observe_from(
    tables: _Tables, y: FloatArray, s_post: FloatArray, action: IntArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """d, r and the new posterior sd of observing at ``action`` (< x*) from states y, s_post.

    A state with standardised margin y = (mu - W) / s_post observed with noise s' has
    r = s' / s_post, new posterior sd s2 = s_post s' / sqrt(s_post^2 + s'^2) and
    d = (mu - W) / s2 = y sqrt(1 + 1 / r^2).
    """
    s_new = tables.noise[action]
    r = s_new / s_post
    d = y * np.sqrt(1.0 + 1.0 / (r * r))
    s2 = s_post * s_new / np.sqrt(s_post * s_post + s_new * s_new)
    return d, r, s2


# -- the forest ----------------------------------------------------------------------------


@dataclass(slots=True)
class _Nodes:
    """Open nodes as a structure of arrays (one row per node)."""

    node_id: IntArray
    cand: IntArray  # candidate index
    xi: IntArray  # grid index of the observation that produced the node
    mu: FloatArray  # prior mean (before that observation)
    sigma: FloatArray  # prior sd
    s_post: FloatArray  # posterior sd after it
    d: FloatArray  # (mu - W) / s_post
    r: FloatArray  # s(x) / sigma
    reach: FloatArray
    f: FloatArray  # F of the node through its K bins
    p_bar: FloatArray
    depth: IntArray

    @classmethod
    def empty(cls) -> _Nodes:
        i = np.empty(0, dtype=np.intp)
        f = np.empty(0)
        return cls(i, i, i, f, f, f, f, f, f, f, f, i)

    def __len__(self) -> int:
        return int(self.node_id.size)

    def take(self, which: IntArray | BoolArray) -> _Nodes:
        return _Nodes(
            self.node_id[which],
            self.cand[which],
            self.xi[which],
            self.mu[which],
            self.sigma[which],
            self.s_post[which],
            self.d[which],
            self.r[which],
            self.reach[which],
            self.f[which],
            self.p_bar[which],
            self.depth[which],
        )

    @staticmethod
    def concat(parts: list[_Nodes]) -> _Nodes:
        if not parts:
            return _Nodes.empty()
        return _Nodes(
            *(
                np.concatenate([getattr(p, name) for p in parts])
                for name in (
                    "node_id",
                    "cand",
                    "xi",
                    "mu",
                    "sigma",
                    "s_post",
                    "d",
                    "r",
                    "reach",
                    "f",
                    "p_bar",
                    "depth",
                )
            )
        )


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
    """Actual improvement F(node) - cost after expansion, >= 0."""
    evaluations: int
    """(bin x action) evaluations the step performed."""


@dataclass(slots=True)
class _Expanded:
    """Per expanded node: its bins and the choice made for each (kept for plan export)."""

    node_id: IntArray  # (E,)
    weight: FloatArray  # (E, K) bin probabilities given the unknown outcome
    mu: FloatArray  # (E, K) bin-state posterior means
    choice: IntArray  # (E, K) grid index of the chosen next observation
    child: IntArray  # (E, K) node id of the new open node, -1 for none


@dataclass(slots=True)
class _Archive:
    """Every node ever created and every expansion, for exporting plan trees."""

    nodes: list[_Nodes] = field(default_factory=list)
    expanded: list[_Expanded] = field(default_factory=list)


class PlanForest:
    """The plan trees of every candidate first observation point of one episode.

    Candidates are the grid points at or ahead of ``origin`` (within :data:`POSITION_TOLERANCE`);
    candidate ``c`` observes first at ``x[c]``. The last candidate is always x*, whose plan is
    the root's feasible plan (no open node). :attr:`c_temp` holds every candidate's current
    C_temp counted from ``origin``; :meth:`expand` refines the chosen candidates by one step.
    """

    def __init__(
        self,
        world: World,
        origin: float,
        belief: Belief,
        *,
        settings: PlannerSettings | None = None,
        archive: bool = True,
    ) -> None:
        settings = PlannerSettings() if settings is None else settings
        check_belief(belief)
        check_on_corridor(world, origin, "origin")
        settings.check(world)
        self.world = world
        self.settings = settings
        self.origin = float(origin)
        self.belief = belief
        self.min_reach = settings.min_reach
        self._t = _Tables.of(world, settings)
        t = self._t
        first = int(np.searchsorted(t.x, self.origin - POSITION_TOLERANCE, side="left"))
        first = min(first, t.n - 1)
        #: Grid index of each candidate's first observation point.
        self.cand_index: IntArray = np.arange(first, t.n, dtype=np.intp)
        #: Each candidate's first observation point [m].
        self.cand_x: FloatArray = t.x[self.cand_index]
        n_cand = self.cand_index.size
        #: Times each candidate has been expanded.
        self.depth: IntArray = np.zeros(n_cand, dtype=np.intp)
        self._archive = _Archive() if archive else None
        self._next_id = 0

        # the root's feasible plan, and every candidate's first observation
        p_root = float(prob_passable(world, belief.mu, belief.sigma))
        #: F of the root: move to x*, observe exactly, act [s from origin].
        self.f_root = float(t.feasible(self.origin, np.asarray(p_root)))
        noisy = self.cand_index[:-1]
        sig = np.full(noisy.size, belief.sigma)
        mu = np.full(noisy.size, belief.mu)
        s_new = t.noise[noisy]
        r = s_new / sig
        s_post = sig * s_new / np.sqrt(sig * sig + s_new * s_new)
        d = (mu - t.width) / s_post
        split = _split(t, d, r)
        spb = np.sum(split.mass * ndtr(split.y_bar), axis=1)
        p_bar = _safe_ratio(spb, split.p_unknown)
        f_node = t.child_base[noisy] + p_bar * t.dpd
        c_temp = np.empty(n_cand)
        look = look_cost(world, self.origin, t.x[noisy], split.p_pass, split.p_imp)
        c_temp[:-1] = look + split.p_unknown * f_node
        c_temp[-1] = self.f_root
        #: C_temp of each candidate [s from origin].
        self.c_temp: FloatArray = c_temp
        roots = _Nodes(
            node_id=self._ids(noisy.size),
            cand=np.arange(noisy.size, dtype=np.intp),
            xi=noisy.copy(),
            mu=mu,
            sigma=sig,
            s_post=s_post,
            d=d,
            r=r,
            reach=split.p_unknown,
            f=f_node,
            p_bar=p_bar,
            depth=np.zeros(noisy.size, dtype=np.intp),
        )
        if self._archive is not None:
            self._archive.nodes.append(roots)
        self._frontier = roots.take(roots.reach >= self.min_reach)

    # -- bookkeeping ---------------------------------------------------------------------

    def _ids(self, count: int) -> IntArray:
        ids = np.arange(self._next_id, self._next_id + count, dtype=np.intp)
        self._next_id += count
        return ids

    @property
    def n_candidates(self) -> int:
        """Number of candidates (the last one is x*)."""
        return int(self.cand_index.size)

    def _mask(self, candidates: BoolArray | None) -> BoolArray:
        if candidates is None:
            return np.ones(len(self._frontier), dtype=bool)
        chosen = np.asarray(candidates, dtype=bool)
        if chosen.shape != (self.n_candidates,):
            raise ValueError(
                f"candidates must be a boolean mask of shape ({self.n_candidates},); "
                f"got shape {chosen.shape}"
            )
        return np.asarray(chosen[self._frontier.cand], dtype=bool)

    def open_counts(self) -> IntArray:
        """Expandable open nodes (reach >= min_reach) of each candidate."""
        return np.bincount(self._frontier.cand, minlength=self.n_candidates).astype(np.intp)

    def evaluations(self, candidates: BoolArray | None = None) -> int:
        """(bin x action) evaluations the next :meth:`expand` of ``candidates`` will perform."""
        xi = self._frontier.xi[self._mask(candidates)]
        return int(self._t.k_bins * np.sum(self._t.n - 1 - xi))

    def frontier(
        self, candidates: BoolArray | None = None
    ) -> tuple[IntArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """The expandable open nodes of ``candidates``: (cand, reach, dC_ub, sigma^2, p(b))."""
        nodes = self._frontier.take(self._mask(candidates))
        return nodes.cand, nodes.reach, self._dc_ub(nodes), nodes.s_post**2, nodes.p_bar

    def _dc_ub(self, nodes: _Nodes) -> FloatArray:
        t = self._t
        informed = nodes.p_bar * t.pass_[nodes.xi] + (1.0 - nodes.p_bar) * t.detour[nodes.xi]
        return np.asarray(nodes.f - informed, dtype=np.float64)

    # -- expansion -----------------------------------------------------------------------

    def expand(self, candidates: BoolArray | None = None) -> ExpansionRecord:
        """Expand every expandable open node of ``candidates`` (default all): one step.

        C_temp and depth of those candidates are updated; the new open nodes replace the
        expanded ones. Returns one row per expanded node.
        """
        t = self._t
        mask = self._mask(candidates)
        nodes = self._frontier.take(mask)
        keep = self._frontier.take(~mask)
        if candidates is None:
            self.depth += 1
        else:
            self.depth[np.asarray(candidates, dtype=bool)] += 1
        n_nodes = len(nodes)
        k_bins = t.k_bins
        if n_nodes == 0:
            empty = np.empty(0)
            return ExpansionRecord(np.empty(0, dtype=np.intp), empty, empty, empty, empty, empty, 0)
        split = _split(t, nodes.d, nodes.r)
        weight = split.mass / np.where(split.p_unknown > 0.0, split.p_unknown, 1.0)[:, None]
        weight[split.p_unknown <= 0.0] = 1.0 / k_bins
        y = split.y_bar  # (N, K) states' standardised margins
        f_star = t.feasible(t.x[nodes.xi][:, None], ndtr(y))  # cost of going to x*
        best, choice, child_punk, child_spb = self._best_actions(nodes, y, f_star)
        gain = np.maximum(f_star - best, 0.0)
        improvement = np.sum(weight * gain, axis=1)
        self.c_temp -= np.bincount(
            nodes.cand, weights=nodes.reach * improvement, minlength=self.n_candidates
        )

        # the new open nodes
        has_child = choice < t.n - 1
        rows, cols = np.nonzero(has_child)
        parent_s = nodes.s_post[rows]
        y_c = y[rows, cols]
        act = choice[rows, cols]
        d_c, r_c, s2 = _observe_from(t, y_c, parent_s, act)
        mu_c = t.width + parent_s * y_c
        punk = child_punk[rows, cols]
        p_bar_c = _safe_ratio(child_spb[rows, cols], punk)
        children = _Nodes(
            node_id=self._ids(rows.size),
            cand=nodes.cand[rows],
            xi=act,
            mu=mu_c,
            sigma=parent_s,
            s_post=s2,
            d=d_c,
            r=r_c,
            reach=nodes.reach[rows] * weight[rows, cols] * punk,
            f=t.child_base[act] + p_bar_c * t.dpd,
            p_bar=p_bar_c,
            depth=nodes.depth[rows] + 1,
        )
        if self._archive is not None:
            child_id = np.full((n_nodes, k_bins), -1, dtype=np.intp)
            child_id[rows, cols] = children.node_id
            self._archive.nodes.append(children)
            self._archive.expanded.append(
                _Expanded(
                    node_id=nodes.node_id,
                    weight=weight,
                    mu=t.width + nodes.s_post[:, None] * y,
                    choice=choice,
                    child=child_id,
                )
            )
        self._frontier = _Nodes.concat([keep, children.take(children.reach >= self.min_reach)])
        return ExpansionRecord(
            cand=nodes.cand,
            reach=nodes.reach,
            dc_ub=self._dc_ub(nodes),
            sigma2=nodes.s_post**2,
            p=nodes.p_bar,
            improvement=improvement,
            evaluations=int(k_bins * np.sum(t.n - 1 - nodes.xi)),
        )

    def _best_actions(
        self, nodes: _Nodes, y: FloatArray, f_star: FloatArray
    ) -> tuple[FloatArray, IntArray, FloatArray, FloatArray]:
        """Best next observation of every (node, bin) state, over all grid points in (x, x*].

        Returns the best cost, the chosen grid index, and for the chosen action its unknown
        probability and sum_j mass_j p_j of its bins (for the child's p_bar), all (N, K).
        """
        t = self._t
        n_nodes, k_bins = y.shape
        pair_xi = np.repeat(nodes.xi, k_bins)
        pair_s = np.repeat(nodes.s_post, k_bins)
        pair_y = y.ravel()
        pair_pass_here = np.repeat(t.pass_[nodes.xi], k_bins)
        pair_x = np.repeat(t.x[nodes.xi], k_bins)
        n_act = t.n - 2 - pair_xi  # noisy actions strictly between x and x*
        total = int(n_act.sum())
        best = f_star.ravel().copy()
        choice = np.full(best.size, t.n - 1, dtype=np.intp)
        punk_out = np.zeros(best.size)
        spb_out = np.zeros(best.size)
        if total > 0:
            has = n_act > 0
            starts = np.cumsum(n_act) - n_act
            pair_of = np.repeat(np.arange(best.size, dtype=np.intp), n_act)
            action = np.arange(total, dtype=np.intp) - starts[pair_of] + pair_xi[pair_of] + 1
            cost = np.empty(total)
            punk = np.empty(total)
            spb = np.empty(total)
            step = max(1, _CHUNK_ELEMENTS // (k_bins + 1))
            for lo in range(0, total, step):
                hi = min(total, lo + step)
                pair = pair_of[lo:hi]
                act = action[lo:hi]
                d, r, _ = _observe_from(t, pair_y[pair], pair_s[pair], act)
                split = _split(t, d, r)
                s = np.einsum("ij,ij->i", split.mass, ndtr(split.y_bar))
                punk[lo:hi] = split.p_unknown
                spb[lo:hi] = s
                # (x' - x)/v + pass(x') = pass(x): the travel folds into the pass term
                cost[lo:hi] = (
                    t.t_obs
                    + split.p_pass * pair_pass_here[pair]
                    + (1.0 - split.p_pass) * (t.x[act] - pair_x[pair]) * t.inv_v
                    + split.p_imp * t.detour[act]
                    + split.p_unknown * t.child_base[act]
                    + s * t.dpd
                )
            seg_starts = starts[has]
            seg_min = np.minimum.reduceat(cost, seg_starts)
            where_min = np.where(
                cost == np.repeat(seg_min, n_act[has]), np.arange(total, dtype=np.intp), total
            )
            first = np.minimum.reduceat(where_min, seg_starts)
            pairs = np.flatnonzero(has)
            better = seg_min < best[pairs]
            win = pairs[better]
            at = first[better]
            best[win] = seg_min[better]
            choice[win] = action[at]
            punk_out[win] = punk[at]
            spb_out[win] = spb[at]
        shape = (n_nodes, k_bins)
        return (
            best.reshape(shape),
            choice.reshape(shape),
            punk_out.reshape(shape),
            spb_out.reshape(shape),
        )

    # -- export --------------------------------------------------------------------------

    def plan(self, candidate: int) -> Plan:
        """The plan tree of ``candidate`` as it stands (open nodes follow the feasible plan)."""
        if self._archive is None:
            raise RuntimeError("this forest keeps no archive (archive=False); it cannot export")
        if not 0 <= candidate < self.n_candidates:
            raise IndexError(f"candidate must lie in [0, {self.n_candidates}); got {candidate}")
        t = self._t
        nodes = _Nodes.concat(self._archive.nodes)
        row_of = {int(i): n for n, i in enumerate(nodes.node_id)}
        expanded = {
            int(i): (e, row) for e in self._archive.expanded for row, i in enumerate(e.node_id)
        }
        x_star = float(t.x[-1])
        k = self.world.k

        def observation(xi: int, node_id: int, mu: float, sigma: float) -> PlanObservation:
            belief = Belief(mu, sigma)
            if xi == t.n - 1:
                return PlanObservation(x_star, belief, None)
            n = row_of[node_id]
            s_post = float(nodes.s_post[n])
            pred = math.sqrt(sigma * sigma + float(t.noise[xi]) ** 2)
            r = float(nodes.r[n])
            d = float(nodes.d[n])
            z_lo = mu + pred * r * (-k - d)
            z_hi = mu + pred * r * (k - d)
            entry = expanded.get(node_id)
            bins: tuple[PlanBin, ...] | None = None
            if entry is not None:
                e, row = entry
                bins = tuple(
                    PlanBin(
                        probability=float(e.weight[row, j]),
                        belief=Belief(float(e.mu[row, j]), s_post),
                        next=observation(
                            int(e.choice[row, j]),
                            int(e.child[row, j]),
                            float(e.mu[row, j]),
                            s_post,
                        ),
                    )
                    for j in range(t.k_bins)
                )
            return PlanObservation(
                float(t.x[xi]), belief, PlanUnknown(z_lo, z_hi, float(nodes.reach[n]), bins)
            )

        xi = int(self.cand_index[candidate])
        root_id = candidate if xi < t.n - 1 else -1
        root = observation(xi, root_id, self.belief.mu, self.belief.sigma)
        return Plan(origin=self.origin, cost=float(self.c_temp[candidate]), root=root)


def _safe_ratio(num: FloatArray, den: FloatArray) -> FloatArray:
    """num / den, and 0.5 where den is 0 (an impossible outcome: its p never matters)."""
    ok = den > 0.0
    ratio = num / np.where(ok, den, 1.0)
    return np.asarray(np.clip(np.where(ok, ratio, 0.5), 0.0, 1.0), dtype=np.float64)
