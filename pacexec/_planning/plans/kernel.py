"""The one-step kernel of plan trees: world tables, the K-bin split, evaluating next points.

Split out of :mod:`.forest` so that the forest reads as bookkeeping: everything
here is a function of the world's tables and flat arrays (no tree), vectorised over nodes, bins
and actions. The rule the kernel serves is described in :mod:`pacexec._planning.plans.forest`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.special import ndtr

from ..._model.belief import Belief
from ..._model.candidates import CandidateTables, PlanningWorld

__all__ = [
    "CHUNK_ELEMENTS",
    "Evaluated",
    "Split",
    "SplitWork",
    "Tables",
    "candidate_rows",
    "dc_upper_bound",
    "evaluate",
    "node_feasible",
    "observe_from",
    "open_feasible",
    "root_nodes",
    "safe_ratio",
    "split_bins",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
BoolArray = NDArray[np.bool_]

_INV_SQRT_2PI = 1.0 / math.sqrt(2.0 * math.pi)
#: Bin probabilities at or below this count as empty (their conditional mean is the midpoint).
_TINY = 1e-300
#: Target number of float64 elements per chunk of the expansion kernel (cache-sized blocks).
CHUNK_ELEMENTS = 1 << 15


# -- world tables ------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Tables:
    """The world's candidates (:class:`~pacexec._model.candidates.CandidateTables`) with the
    constants of the K-bin split, so the kernel only gathers."""

    points: FloatArray  # (n,) or (n, 2): the candidates, the exact point last
    noise: FloatArray  # s(x); 0 at x*
    pass_: FloatArray
    detour: FloatArray
    to_exact: FloatArray  # d(x, x*) [m]
    child_base: FloatArray  # F(x, p) = child_base + p * dpd
    action_start: IntArray  # (n + 1,): the next points of x are action[start[x]:start[x + 1]]
    action: IntArray
    action_distance: FloatArray  # d(x, x') [m]
    action_pass: FloatArray  # d(x, x') / v_max + pass(x') [s]
    action_count: IntArray  # (n,)
    dpd: float  # pass(x*) - detour(x*)
    y_edges: FloatArray  # K+1 edges of [-k, k]
    y_mid: FloatArray  # K midpoints
    half_dy: float
    n: int
    k_bins: int
    inv_v: float
    t_obs: float
    width: float
    hallway: bool
    """A state may take the hallway where it stands (``World.detour_now``)."""

    @classmethod
    def of(cls, world: PlanningWorld[Any], space: CandidateTables, n_bins: int) -> Tables:
        k_bins = n_bins
        edges = np.linspace(-world.k, world.k, k_bins + 1)
        pass_star = float(space.pass_[-1])
        det_star = float(space.detour[-1])
        base = space.to_exact / world.v_max + world.t_obs + det_star
        return cls(
            points=space.points,
            noise=space.noise,
            pass_=space.pass_,
            detour=space.detour,
            to_exact=space.to_exact,
            child_base=base,
            action_start=space.action_start,
            action=space.action,
            action_distance=space.action_distance,
            action_pass=space.action_pass,
            action_count=space.action_count,
            dpd=pass_star - det_star,
            y_edges=edges,
            y_mid=0.5 * (edges[1:] + edges[:-1]),
            half_dy=world.k / k_bins,
            n=space.n,
            k_bins=k_bins,
            inv_v=1.0 / world.v_max,
            t_obs=world.t_obs,
            width=world.robot_width,
            hallway=world.detour_now,
        )

    def feasible_at(self, xi: IntArray | int, p: FloatArray) -> FloatArray:
        """F(x, p) of candidates at indices ``xi`` (broadcast against ``p``)."""
        return self.feasible_from(self.to_exact[xi], p)

    def feasible_from(self, to_exact: FloatArray | float, p: FloatArray) -> FloatArray:
        """F(position, p) of positions ``to_exact`` metres from x*."""
        return np.asarray(
            np.asarray(to_exact) * self.inv_v + self.child_base[-1] + p * self.dpd,
            dtype=np.float64,
        )

    def without_looking(self, xi: IntArray, f_look: FloatArray) -> FloatArray:
        """The best plan of bin states at candidate indices ``xi`` (broadcast against ``f_look``,
        their feasible plans F) that makes no further noisy look: F, or the hallway from where
        they stand (detour(x), docs/model.md section 10) when the world allows it."""
        if not self.hallway:
            return f_look
        return np.minimum(f_look, self.detour[xi])

    def takes_hallway(self, xi: int, f_look: float) -> bool:
        """Whether a bin state at candidate index ``xi`` whose best plan makes no noisy look takes
        the hallway rather than F (strictly cheaper: a tie keeps the look at x*)."""
        return self.hallway and float(self.detour[xi]) < f_look

    def evaluations(self, xi: IntArray) -> int:
        """(bin x action) evaluations of expanding open nodes at candidate indices ``xi``: K
        for each next point and for x*."""
        return int(self.k_bins * np.sum(self.action_count[xi] + 1))


# -- the kernel ----------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Split:
    """Outcome probabilities and bins of observations, one row per (state, action)."""

    p_pass: FloatArray  # (M,)
    p_imp: FloatArray  # (M,)
    p_unknown: FloatArray  # (M,)
    mass: FloatArray  # (M, K): unconditional bin probabilities, summing to p_unknown
    y_bar: FloatArray  # (M, K): standardised posterior margin at each bin's conditional mean


class SplitWork:
    """Reusable buffers of :func:`split_bins` for up to ``rows`` rows of K bins: its
    temporaries, bins-major ((K or K + 1) x rows, so that every operation runs along the
    rows), and its (rows, K) results (views of them, so a loop over chunks allocates little)."""

    __slots__ = ("am", "e", "g", "lead", "m", "mass", "mass_t", "phi", "y_bar")

    def __init__(self, rows: int, k_bins: int) -> None:
        self.e = np.empty((k_bins + 1, rows))
        self.g = np.empty((k_bins + 1, rows))
        self.m = np.empty((k_bins, rows))
        self.am = np.empty((k_bins, rows))
        self.lead = np.empty((k_bins, rows))
        self.mass_t = np.empty((k_bins, rows))
        self.mass = np.empty((rows, k_bins))
        self.y_bar = np.empty((rows, k_bins))
        #: Free for the caller (e.g. Phi of the bins' margins).
        self.phi = np.empty((rows, k_bins))


def split_bins(
    tables: Tables, d: FloatArray, r: FloatArray, work: SplitWork | None = None
) -> Split:
    """Split observations with margin ``d`` and noise ratio ``r`` (both (M,)) into K bins.

    u = r (y - d) ~ N(0, 1); the unknown interval is y in [-k, k]. The normal tail on the far
    side is mirrored (Phi(b) - Phi(a) = Phi(-a) - Phi(-b)) so that bin probabilities keep their
    relative precision, and phi(a) - phi(b) is formed as phi(|m| - h) (1 - exp(-2|m|h)) (m the
    bin's midpoint, h its half-width in u) so that narrow bins do not cancel.

    The work runs bins-major (each operation along the M rows: numpy is slow along short
    rows of K); the results are (M, K), C-contiguous. With ``work`` they are views of its
    buffers (valid until its next use).
    """
    n = d.size
    w = SplitWork(n, tables.k_bins) if work is None else work
    e = np.subtract(tables.y_edges[:, None], d, out=w.e[:, :n])
    e *= r  # (K+1, M) edges in u
    neg = d < 0.0
    sgn = np.where(neg, -1.0, 1.0)
    g = np.multiply(e, sgn, out=w.g[:, :n])
    ndtr(g, out=g)
    mass = np.subtract(g[1:], g[:-1], out=w.mass_t[:, :n])
    mass *= sgn
    np.maximum(mass, 0.0, out=mass)
    g0 = g[0]
    gk = g[-1]
    p_imp = np.where(neg, 1.0 - g0, g0)
    p_pass = np.where(neg, gk, 1.0 - gk)
    p_unknown = np.maximum((gk - g0) * sgn, 0.0)
    # conditional means of u in each bin: (phi(a) - phi(b)) / (Phi(b) - Phi(a)), with
    # phi(m - h) - phi(m + h) = sign(m) phi(|m| - h) (1 - exp(-2 |m| h))
    m = np.add(e[:-1], e[1:], out=w.m[:, :n])
    m *= 0.5
    am = np.abs(m, out=w.am[:, :n])
    lead = np.subtract(am, tables.half_dy * r, out=w.lead[:, :n])
    np.square(lead, out=lead)
    lead *= -0.5
    np.exp(lead, out=lead)
    am *= (-2.0 * tables.half_dy) * r
    np.expm1(am, out=am)
    lead *= am
    lead *= -_INV_SQRT_2PI
    np.copysign(lead, m, out=lead)
    ok = mass > _TINY
    every = bool(ok.all())
    den = np.multiply(mass, r, out=m)  # m is spent
    if not every:
        den[~ok] = 1.0
    lead /= den
    lead += d
    y_bar = lead if every else np.where(ok, lead, tables.y_mid[:, None])
    np.maximum(y_bar, tables.y_edges[:-1, None], out=y_bar)
    np.minimum(y_bar, tables.y_edges[1:, None], out=y_bar)
    mass_out = w.mass[:n]
    mass_out[...] = mass.T
    y_out = w.y_bar[:n]
    y_out[...] = y_bar.T
    return Split(p_pass, p_imp, p_unknown, mass_out, y_out)


def observe_from(
    tables: Tables, y: FloatArray, s_post: FloatArray, action: IntArray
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


def open_feasible(
    t: Tables, xi: IntArray, mass: FloatArray, phi: FloatArray, p_unknown: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """F of open nodes at candidate indices ``xi`` through their K bins when the hallway is allowed:
    each bin state goes on to x* or takes the hallway where it stands, whichever is cheaper
    (its :meth:`Tables.without_looking`), so expanding the node never makes it worse.

    ``mass`` (M, K) are the bins' unconditional probabilities, ``phi`` (M, K) their p(b_j),
    ``p_unknown`` (M,) their sum. Returns (F of each node, sum_j mass_j F_j); a node that
    cannot be reached (``p_unknown`` 0) gets its equal-weight F."""
    f_bins = t.child_base[xi][:, None] + phi * t.dpd
    np.minimum(f_bins, t.detour[xi][:, None], out=f_bins)
    f_sum = np.einsum("ij,ij->i", mass, f_bins)
    reach = p_unknown > 0.0
    f = np.where(reach, f_sum / np.where(reach, p_unknown, 1.0), f_bins.mean(axis=1))
    return np.asarray(f, dtype=np.float64), np.asarray(f_sum, dtype=np.float64)


def node_feasible(
    t: Tables,
    xi: IntArray,
    mass: FloatArray,
    phi: FloatArray,
    p_unknown: FloatArray,
    *,
    p_bar: FloatArray,
) -> FloatArray:
    """F of open nodes at candidate indices ``xi``: through their bins with the hallway in them
    (:func:`open_feasible`) where the world allows it, else F(x, p_bar) (linear in p)."""
    if t.hallway:
        return open_feasible(t, xi, mass, phi, p_unknown)[0]
    return np.asarray(t.child_base[xi] + p_bar * t.dpd, dtype=np.float64)


def dc_upper_bound(t: Tables, xi: IntArray, f: FloatArray, p_bar: FloatArray) -> FloatArray:
    """dC_ub of open nodes at candidate indices ``xi``: F - (p pass(x) + (1 - p) detour(x))."""
    return np.asarray(f - informed_cost(t, xi, p_bar), dtype=np.float64)


def informed_cost(t: Tables, xi: IntArray, p_bar: FloatArray) -> FloatArray:
    """p pass(x) + (1 - p) detour(x): a node's cost with the gate's truth known at its point, a
    lower bound of every plan from it (travel obeys the triangle inequality, a look only adds
    t_obs)."""
    return np.asarray(p_bar * t.pass_[xi] + (1.0 - p_bar) * t.detour[xi], dtype=np.float64)


def safe_ratio(num: FloatArray, den: FloatArray) -> FloatArray:
    """num / den, and 0.5 where den is 0 (an impossible outcome: its p never matters)."""
    ok = den > 0.0
    ratio = num / np.where(ok, den, 1.0)
    return np.asarray(np.clip(np.where(ok, ratio, 0.5), 0.0, 1.0), dtype=np.float64)


@dataclass(frozen=True, slots=True)
class Evaluated:
    """Every (state, action) evaluation of one expansion, flat, grouped by state."""

    best: FloatArray  # (P,) best one-step cost per state (x* included)
    first: IntArray  # (P,) flat row of the chosen action, -1 when x* is chosen
    pair_of: IntArray  # (E,) state of each evaluation
    action: IntArray  # (E,)
    cost: FloatArray  # (E,) one-step cost (the child's F for its unknown outcome)
    punk: FloatArray  # (E,)
    spb: FloatArray  # (E,) sum_j mass_j p_j of the child's bins
    f_child: FloatArray  # (E,) F of the child (through its bins, the hallway in them if allowed)


def evaluate(
    t: Tables, xi: IntArray, s_post: FloatArray, y: FloatArray, f_star: FloatArray
) -> Evaluated:
    """Every state's one-step cost of each of its node's next points.

    A state of a node at candidate i evaluates the next points of i (:attr:`Tables.action`;
    on the corridor the grid points i, i + 1, ..., n - 2, i itself a look in place: no
    travel, the same noise s(x), a new independent measurement); x* is ``f_star``. The
    child's unknown outcome is charged its F. Ties keep x*, then the first next point (the
    nearest).
    """
    k_bins = y.shape[1]
    pair_xi = np.repeat(xi, k_bins)
    pair_s = np.repeat(s_post, k_bins)
    pair_y = y.ravel()
    n_act = t.action_count[pair_xi]  # noisy next points (x* excluded)
    total = int(n_act.sum())
    best = f_star.ravel().copy()
    first = np.full(best.size, -1, dtype=np.intp)
    starts = np.cumsum(n_act) - n_act
    pair_of = np.repeat(np.arange(best.size, dtype=np.intp), n_act)
    slot = np.arange(total, dtype=np.intp) - starts[pair_of] + t.action_start[pair_xi][pair_of]
    action = t.action[slot]
    cost = np.empty(total)
    punk = np.empty(total)
    spb = np.empty(total)
    f_child = np.empty(total)
    step = max(1, CHUNK_ELEMENTS // (k_bins + 1))
    work = SplitWork(min(step, total), k_bins)
    for lo in range(0, total, step):
        hi = min(total, lo + step)
        pair = pair_of[lo:hi]
        act = action[lo:hi]
        at = slot[lo:hi]
        d, r, _ = observe_from(t, pair_y[pair], pair_s[pair], act)
        split = split_bins(t, d, r, work)
        phi = ndtr(split.y_bar, out=work.phi[: hi - lo])
        s = np.einsum("ij,ij->i", split.mass, phi)
        punk[lo:hi] = split.p_unknown
        spb[lo:hi] = s
        # passing is d(x, x')/v + pass(x') (Tables.action_pass) and the travel is paid on
        # every other outcome: together the travel always, plus p_pass pass(x')
        if t.hallway:
            f_child[lo:hi], f_sum = open_feasible(t, act, split.mass, phi, split.p_unknown)
            cost[lo:hi] = (
                t.t_obs
                + split.p_pass * t.action_pass[at]
                + (1.0 - split.p_pass) * t.action_distance[at] * t.inv_v
                + split.p_imp * t.detour[act]
                + f_sum
            )
        else:
            f_child[lo:hi] = t.child_base[act] + safe_ratio(s, split.p_unknown) * t.dpd
            cost[lo:hi] = (
                t.t_obs
                + split.p_pass * t.action_pass[at]
                + (1.0 - split.p_pass) * t.action_distance[at] * t.inv_v
                + split.p_imp * t.detour[act]
                + split.p_unknown * t.child_base[act]
                + s * t.dpd
            )
    if total > 0:
        has = n_act > 0
        seg_starts = starts[has]
        seg_min = np.minimum.reduceat(cost, seg_starts)
        where_min = np.where(
            cost == np.repeat(seg_min, n_act[has]), np.arange(total, dtype=np.intp), total
        )
        at = np.minimum.reduceat(where_min, seg_starts)
        pairs = np.flatnonzero(has)
        better = seg_min < best[pairs]
        best[pairs[better]] = seg_min[better]
        first[pairs[better]] = at[better]
    return Evaluated(best, first, pair_of, action, cost, punk, spb, f_child)


def candidate_rows(
    t: Tables,
    ev: Evaluated,
    pair_reach: FloatArray,
    is_choice: BoolArray,
    *,
    min_reach: float,
    gain_floor: float,
) -> IntArray:
    """Evaluations worth a prediction: the choices, and the others whose gain could pass
    ``min_gain`` even if their child improved by its whole dC_ub (chunked: no large
    temporaries)."""
    out = [np.flatnonzero(is_choice)]
    step = CHUNK_ELEMENTS * 8
    for lo in range(0, ev.cost.size, step):
        hi = min(ev.cost.size, lo + step)
        pair = ev.pair_of[lo:hi]
        act = ev.action[lo:hi]
        punk = ev.punk[lo:hi]
        reach = pair_reach[pair]
        p_bar = safe_ratio(ev.spb[lo:hi], punk)
        dc_ub = dc_upper_bound(t, act, ev.f_child[lo:hi], p_bar)
        gain = ev.best[pair] - ev.cost[lo:hi] + punk * np.maximum(dc_ub, 0.0)
        maybe = ~is_choice[lo:hi] & (reach * punk >= min_reach) & (reach * gain > gain_floor)
        out.append(lo + np.flatnonzero(maybe))
    rows: IntArray = np.sort(np.concatenate(out))
    return rows


def root_nodes(
    t: Tables, belief: Belief, noisy: IntArray
) -> tuple[
    FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, Split, FloatArray, FloatArray
]:
    """The root nodes of first looks at ``noisy`` from ``belief``: (sigma, mu, r, s_post, d,
    their split, p_bar, F)."""
    sig = np.full(noisy.size, belief.sigma)
    mu = np.full(noisy.size, belief.mu)
    s_new = t.noise[noisy]
    r = s_new / sig
    s_post = sig * s_new / np.sqrt(sig * sig + s_new * s_new)
    d = (mu - t.width) / s_post
    split = split_bins(t, d, r)
    phi = ndtr(split.y_bar)
    spb = np.sum(split.mass * phi, axis=1)
    p_bar = safe_ratio(spb, split.p_unknown)
    f_node = node_feasible(t, noisy, split.mass, phi, split.p_unknown, p_bar=p_bar)
    return sig, mu, r, s_post, d, split, p_bar, f_node
