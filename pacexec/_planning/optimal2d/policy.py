"""The solved one-gate programme in 2-D (:class:`OptimalPolicy2D`): its tables and its policy.

The method is the package docstring's: tables V(P, m, u) over a log-even precision grid shared
by every look point m, solved from the highest precision down; a look whose new precision falls
inside the row's own cell reads the row itself, and that row is the fixed point of a monotone
contraction, found by value iteration from an upper bound.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import ndtr, ndtri

from ..._model.world import Belief, check_belief
from ..optimal.policy import HALLWAY
from ..optimal.resolution import Resolution
from .problem import GateProblem

__all__ = [
    "DEFAULT_RESOLUTION",
    "HALLWAY",
    "MAX_SOLVE_WORK",
    "OptimalPolicy2D",
    "check_solvable",
    "solve_work",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
BoolArray = NDArray[np.bool_]

DEFAULT_RESOLUTION = Resolution(n_u=49, n_precision=41, n_quad=16, max_looks=4)
"""The 2-D default: one precision grid serves every look point, so it needs more nodes than the
1-D tables (whose first rows are exact); u and the quadrature can be coarser (see the package
docstring, "Accuracy")."""

#: The most work (n_precision x n_u x looks x (looks + n_quad)) one solve may take.
MAX_SOLVE_WORK = 3e9
#: Work done per second, about, for messages (measured with benchmarks/optimal2d.py).
WORK_PER_SECOND = 1e8

#: Keeps Gauss-Legendre points off probability 0 and 1 when the unknown outcome is impossible.
_Q_FLOOR = 1e-300
_Q_CEIL = 1.0 - 2.0**-53
#: Value iteration of a row that reads itself stops when no value moves by more than this
#: (relative to the row's largest value) ...
_VALUE_TOLERANCE = 1e-13
#: ... or after this many sweeps (each solves the looks in place exactly; what is left is the
#: coupling between points, which settles in a few).
_MAX_SWEEPS = 2000
#: Policy-iteration steps of the looks in place of one row (:func:`_fixed_points`).
_MAX_POLICY_STEPS = 100
#: Looks evaluated together in one block of the policy (bounds the temporary arrays).
_CHUNK = 512


@dataclass(frozen=True, slots=True)
class _Kernel:
    """Noisy looks from states (P, u): their decided cost and p_unknown (n, L_s), and where
    their unknown outcomes read the tables (cell, f (n, L_s, 1); i0, fu (n, L_s, Q))."""

    looks: IntArray
    decided: FloatArray
    p_unknown: FloatArray
    beyond: BoolArray
    cell: IntArray
    f: FloatArray
    i0: IntArray
    fu: FloatArray


def solve_work(n_looks: int, resolution: Resolution) -> float:
    """The work of one solve: n_precision x n_u x looks x (looks + n_quad) (time is linear in
    it, times the sweeps of the rows that read themselves)."""
    r = resolution
    return float(r.n_precision) * r.n_u * n_looks * (n_looks + r.n_quad)


def check_solvable(n_looks: int, resolution: Resolution) -> None:
    """Raise ValueError, naming the fields, if a solve would exceed :data:`MAX_SOLVE_WORK`."""
    work = solve_work(n_looks, resolution)
    if work > MAX_SOLVE_WORK:
        r = resolution
        raise ValueError(
            f"the 2-D optimal reference over {n_looks} candidate observations (looks) takes "
            f"n_precision x n_u x looks x (looks + n_quad) = {r.n_precision} x {r.n_u} x "
            f"{n_looks} x ({n_looks} + {r.n_quad}) = {work:.3g} steps (about "
            f"{work / WORK_PER_SECOND:.3g} s); expected at most {MAX_SOLVE_WORK:.3g}: a "
            f"coarser planner.spacing (fewer looks) or a smaller Resolution n_precision or n_u"
        )


class OptimalPolicy2D:
    """The one-gate DP's tables and its policy, from the robot at any point with ``belief``.

    ``detour_now`` (section 9) offers the hallway from where the robot stands at the root and
    after every unknown outcome; without it every plan looks first and never leaves without a
    decisive look. Looks are indexed as in ``problem`` (its ``points``, ``noise``).
    """

    __slots__ = (
        "_gl_nodes",
        "_gl_weights",
        "_hallway",
        "_increment",
        "_log_precision",
        "_noisy",
        "_tables",
        "_u_nodes",
        "belief",
        "detour_now",
        "problem",
        "resolution",
        "sweeps",
    )

    def __init__(
        self,
        problem: GateProblem,
        belief: Belief,
        resolution: Resolution = DEFAULT_RESOLUTION,
        *,
        detour_now: bool = True,
    ) -> None:
        check_belief(belief)
        if not belief.sigma > 0.0:
            raise ValueError(f"the root belief needs sigma > 0; got {belief.sigma}")
        check_solvable(problem.n_looks, resolution)
        self.problem = problem
        self.belief = belief
        self.resolution = resolution
        self.detour_now = detour_now
        self._noisy: BoolArray = problem.noise > 0.0
        safe = np.where(self._noisy, problem.noise, 1.0)
        self._increment: FloatArray = np.where(self._noisy, 1.0 / safe**2, 0.0)
        self._log_precision = self._precision_grid()
        self._u_nodes: FloatArray = np.linspace(-problem.k, problem.k, resolution.n_u)
        self._hallway: FloatArray = (
            problem.detour.copy() if detour_now else np.full(problem.n_looks, math.inf)
        )
        nodes, weights = np.polynomial.legendre.leggauss(resolution.n_quad)
        self._gl_nodes: FloatArray = (nodes + 1.0) / 2.0
        self._gl_weights: FloatArray = weights / 2.0
        shape = (resolution.n_precision, problem.n_looks, resolution.n_u)
        self._tables: FloatArray = np.zeros(shape)
        self.sweeps = 0
        """Value-iteration sweeps the solve took over all rows (a measure of its work)."""
        self._solve()

    # -- construction ----------------------------------------------------------------------

    def _precision_grid(self) -> FloatArray:
        """log P nodes: from one look at the least informative point to ``max_looks`` looks at
        the most informative noisy one (a look that would pass the top is not offered)."""
        prior = 1.0 / self.belief.sigma**2
        increments = self._increment[self._noisy]
        if increments.size == 0:
            # Only exact looks: no state stays unknown, the tables are never read.
            increments = np.array([prior])
        low = prior + float(increments.min())
        high = prior + self.resolution.max_looks * float(increments.max())
        high = max(high, low * (1.0 + 1e-9))
        grid: FloatArray = np.linspace(math.log(low), math.log(high), self.resolution.n_precision)
        return grid

    def _solve(self) -> None:
        for row in range(self._log_precision.size - 1, -1, -1):
            self._solve_row(row)

    def _solve_row(self, row: int) -> None:
        """Fill table row ``row`` (precision P_row at every look point and u node).

        Looks whose new precision lands at or beyond the next node read finished rows only.
        Looks landing inside this row's own cell read the row itself (weight 1 - f): the row
        is then the fixed point of V = min(others, look in place, looks elsewhere), a monotone
        contraction. Each sweep takes the looks elsewhere from the current row and solves the
        look in place at every point exactly (:func:`_fixed_points`, policy iteration on that
        point's own linear equations), which is where nearly all of the coupling is; the
        sweeps stop when the row repeats to rounding.
        """
        u = self._u_nodes
        travel = self.problem.travel
        noisy = np.flatnonzero(self._noisy)
        precision = np.full(u.size, math.exp(self._log_precision[row]))
        costs = self.look_costs(precision, u)
        log_target = self._log_target(float(precision[0]), noisy)
        own = noisy[(self._cell(log_target) == row) & (log_target <= self._top)]
        costs[:, own] = math.inf
        bound = np.minimum(_min_plus(travel, costs), self._hallway[:, None])
        self._tables[row] = bound
        if own.size == 0:
            return
        constant, matrix = self._in_place_systems(row, own)
        # Looks elsewhere only: the look in place is solved exactly below.
        elsewhere = travel[:, own].copy()
        elsewhere[own, np.arange(own.size)] = math.inf
        kernel = self._kernel(precision, u, own)
        for _ in range(_MAX_SWEEPS):
            self.sweeps += 1
            again = _min_plus(elsewhere, self._read(kernel))
            others = np.minimum(bound, again)
            new = others.copy()
            new[own] = _fixed_points(others[own], constant, matrix)
            change = float(np.max(np.abs(new - self._tables[row])))
            self._tables[row] = new
            if change <= _VALUE_TOLERANCE * float(np.max(np.abs(new))):
                break

    def _in_place_systems(self, row: int, looks: IntArray) -> tuple[FloatArray, FloatArray]:
        """(constant (B, n_u), matrix (B, n_u, n_u)): a look in place at each of ``looks``
        (B points whose new precision stays in row ``row``'s cell) costs
        constant + matrix @ V(point, row, :), the part read from row + 1 in the constant."""
        u = self._u_nodes
        n_u = u.size
        precision = np.full(n_u, math.exp(self._log_precision[row]))
        kernel = self._kernel(precision, u, looks)
        decided, p_unknown, i0, fu = kernel.decided, kernel.p_unknown, kernel.i0, kernel.fu
        f = kernel.f[0, :, 0]  # (B,): one precision, so one weight per look
        upper = self._tables[row + 1][looks]  # (B, n_u)
        b = np.arange(looks.size)[None, :, None]
        read_upper = upper[b, i0] * (1.0 - fu) + upper[b, i0 + 1] * fu
        constant = decided + p_unknown * f[None, :] * (read_upper @ self._gl_weights)
        weight = (p_unknown * (1.0 - f)[None, :])[..., None] * self._gl_weights  # (n_u, B, Q)
        # Scatter the quadrature points' weights onto the u nodes they interpolate between
        # (a bincount over flat indices: many points add onto one node).
        rows = np.arange(n_u)[:, None, None]
        flat = (b * n_u + rows) * n_u + i0
        size = looks.size * n_u * n_u
        matrix = np.bincount(flat.ravel(), (weight * (1.0 - fu)).ravel(), minlength=size)
        matrix += np.bincount((flat + 1).ravel(), (weight * fu).ravel(), minlength=size)
        systems: FloatArray = np.asarray(matrix, dtype=np.float64).reshape(looks.size, n_u, n_u)
        return np.asarray(constant.T, dtype=np.float64), systems

    @property
    def _top(self) -> float:
        return float(self._log_precision[-1]) + 1e-12

    def _log_target(self, precision: float, looks: IntArray) -> FloatArray:
        return np.asarray(np.log(precision + self._increment[looks]), dtype=np.float64)

    def _cell(self, log_precision: FloatArray) -> IntArray:
        """The lower node of the grid cell holding each log precision (clipped to the grid)."""
        grid = self._log_precision
        step = (grid[-1] - grid[0]) / (grid.size - 1)
        # The slack keeps a precision that is a node, up to rounding, in that node's cell.
        cell = np.floor((log_precision - grid[0]) / step + 1e-9).astype(np.intp)
        return np.asarray(np.clip(cell, 0, grid.size - 2), dtype=np.intp)

    # -- evaluation ------------------------------------------------------------------------

    def look_costs(self, precision: ArrayLike, u: ArrayLike) -> FloatArray:
        """(n, L): G(m, P, u), the expected cost from the look point of looking there and acting
        optimally after, for every look m (the travel to it is not included).

        ``precision`` P = 1/sigma^2 and ``u`` = (mu - W)/sigma (broadcast, shape (n,)). A
        noisy look whose new precision would pass the grid's top is not offered (inf).
        """
        p_a, u_a = (
            np.asarray(v, dtype=np.float64).ravel()
            for v in np.broadcast_arrays(
                np.asarray(precision, dtype=np.float64), np.asarray(u, dtype=np.float64)
            )
        )
        problem = self.problem
        costs = np.empty((p_a.size, problem.n_looks))
        exact = np.flatnonzero(~self._noisy)
        if exact.size:
            p = ndtr(u_a)[:, None]
            costs[:, exact] = (
                problem.t_obs + p * problem.pass_cost[exact] + (1.0 - p) * problem.detour[exact]
            )
        noisy = np.flatnonzero(self._noisy)
        for start in range(0, noisy.size, _CHUNK):
            looks = noisy[start : start + _CHUNK]
            costs[:, looks] = self._noisy_costs(p_a, u_a, looks)
        return costs

    def _noisy_costs(self, precision: FloatArray, u: FloatArray, looks: IntArray) -> FloatArray:
        """(n, len(looks)) G of noisy looks, the unknown outcome's expectation from the tables."""
        return self._read(self._kernel(precision, u, looks))

    def _read(self, kernel: _Kernel) -> FloatArray:
        """G of a kernel's looks from the tables as they are now (a sweep rereads them)."""
        table = self._tables
        c, m, i0, fu, f = kernel.cell, kernel.looks, kernel.i0, kernel.fu, kernel.f
        low = table[c, m, i0] * (1.0 - fu) + table[c, m, i0 + 1] * fu
        high = table[c + 1, m, i0] * (1.0 - fu) + table[c + 1, m, i0 + 1] * fu
        continuation = (low * (1.0 - f) + high * f) @ self._gl_weights
        cost = kernel.decided + kernel.p_unknown * continuation
        result: FloatArray = np.where(kernel.beyond, math.inf, cost)
        return result

    def _kernel(self, precision: FloatArray, u: FloatArray, looks: IntArray) -> _Kernel:
        """What noisy ``looks`` from states (P, u) (n,) need of the tables, and where to read.

        In u a look is simple: the new precision is P' = P + 1/s^2 and, before measuring,
        u' ~ N(rho u, rho^2 - 1) with rho^2 = P'/P; passable is u' > k, impassable u' < -k
        (section 1's closed forms written in u). The unknown outcome's integral over u' in
        [-k, k] is taken in probability space with Gauss-Legendre points, as in 1-D.
        """
        problem = self.problem
        k = problem.k
        increment = self._increment[looks][None, :]
        p = precision[:, None]
        target = p + increment
        spread = np.sqrt(increment / p)
        mean = np.sqrt(target / p) * u[:, None]
        a = (-k - mean) / spread
        b = (k - mean) / spread
        p_pass = ndtr(-b)
        p_imp = ndtr(a)
        # Mirror the interval onto the lower tail, where ndtr/ndtri keep relative precision.
        flip = (a + b) > 0.0
        c_lo = ndtr(np.where(flip, -b, a))
        c_hi = ndtr(np.where(flip, -a, b))
        p_unknown = np.maximum(c_hi - c_lo, 0.0)
        q = np.clip(c_lo[..., None] + p_unknown[..., None] * self._gl_nodes, _Q_FLOOR, _Q_CEIL)
        t = ndtri(q)
        t = np.where(flip[..., None], -t, t)
        u1 = mean[..., None] + spread[..., None] * t
        decided = problem.t_obs + p_pass * problem.pass_cost[looks] + p_imp * problem.detour[looks]
        log_target = np.log(target)
        cell, f, i0, fu = self._where(log_target, u1)
        return _Kernel(
            looks=looks[None, :, None],
            decided=decided,
            p_unknown=p_unknown,
            beyond=log_target > self._top,
            cell=cell[..., None],
            f=f[..., None],
            i0=i0,
            fu=fu,
        )

    def _where(
        self, log_target: FloatArray, u1: FloatArray
    ) -> tuple[IntArray, FloatArray, IntArray, FloatArray]:
        """Bilinear weights: (cell, f) in log P (n, L_s) and (i0, fu) in u (n, L_s, Q)."""
        grid = self._log_precision
        step = (grid[-1] - grid[0]) / (grid.size - 1)
        cell = self._cell(log_target)
        f = np.clip((log_target - grid[cell]) / step, 0.0, 1.0)
        k = self.problem.k
        n_u = self._u_nodes.size
        position = (np.clip(u1, -k, k) + k) * ((n_u - 1) / (2.0 * k))
        i0 = np.clip(np.floor(position).astype(np.intp), 0, n_u - 2)
        return cell, f, i0, position - i0

    def _state(self, mu: ArrayLike, sigma: ArrayLike) -> tuple[FloatArray, FloatArray]:
        mu_a, sigma_a = np.broadcast_arrays(
            np.asarray(mu, dtype=np.float64), np.asarray(sigma, dtype=np.float64)
        )
        sigma_f = sigma_a.ravel()
        return 1.0 / sigma_f**2, (mu_a.ravel() - self.problem.robot_width) / sigma_f

    # -- the root --------------------------------------------------------------------------

    def root_costs(self, position: ArrayLike | None = None) -> FloatArray:
        """(L,) the cost of looking first at each look, from ``position`` (default the start)
        with the root belief, then acting optimally (the hallway among the later options with
        ``detour_now``). The hallway at once is :meth:`hallway_cost`."""
        origin = self.problem.map.start if position is None else position
        precision, u = self._state(self.belief.mu, self.belief.sigma)
        costs: FloatArray = self.problem.travel_from(origin) + self.look_costs(precision, u)[0]
        return costs

    def hallway_cost(self, position: ArrayLike | None = None) -> float:
        """The hallway from ``position`` without looking; inf without ``detour_now``."""
        if not self.detour_now:
            return math.inf
        origin = self.problem.map.start if position is None else position
        return self.problem.hallway_from(origin)

    def root_value(self, position: ArrayLike | None = None) -> float:
        """The optimal expected cost from ``position`` (default the start) with the root belief."""
        return min(self.hallway_cost(position), float(self.root_costs(position).min()))

    def first_action(self, position: ArrayLike | None = None) -> int:
        """The look the policy makes first (an index into ``problem.points``), or
        :data:`HALLWAY` when the hallway at once is strictly cheaper than every look."""
        costs = self.root_costs(position)
        best = int(np.argmin(costs))
        return HALLWAY if self.hallway_cost(position) < costs[best] else best

    # -- after an unknown outcome ----------------------------------------------------------

    def _next_costs(self, location: IntArray, mu: ArrayLike, sigma: ArrayLike) -> FloatArray:
        precision, u = self._state(mu, sigma)
        return np.asarray(self.problem.travel[location] + self.look_costs(precision, u))

    def next_action(self, location: ArrayLike, mu: ArrayLike, sigma: ArrayLike) -> IntArray:
        """The policy after an unknown outcome of a look at ``location`` (look indices, (n,))
        with posteriors (mu, sigma): the next look (``location`` itself is a look in place),
        or :data:`HALLWAY` (only with ``detour_now``; test for it before indexing)."""
        where = np.asarray(location, dtype=np.intp).ravel()
        costs = self._next_costs(where, mu, sigma)
        chosen: IntArray = np.argmin(costs, axis=1).astype(np.intp)
        hallway = self._hallway[where] < costs.min(axis=1)
        return np.asarray(np.where(hallway, HALLWAY, chosen), dtype=np.intp)

    def value(self, location: ArrayLike, mu: ArrayLike, sigma: ArrayLike) -> FloatArray:
        """The optimal expected cost from an unknown state at look point ``location`` (n,),
        by one look-ahead over the tables (the cost :meth:`next_action` minimises)."""
        where = np.asarray(location, dtype=np.intp).ravel()
        best = self._next_costs(where, mu, sigma).min(axis=1)
        return np.asarray(np.minimum(best, self._hallway[where]), dtype=np.float64)


def _min_plus(travel: FloatArray, costs: FloatArray) -> FloatArray:
    """(Q, n): min over looks m of travel[q, m] + costs[:, m].T (the split of section 8: the
    travel to the next look is the only part that depends on where the robot stands)."""
    out = np.full((travel.shape[0], costs.shape[0]), math.inf)
    for start in range(0, travel.shape[1], 64):
        block = slice(start, start + 64)
        out = np.minimum(out, (travel[:, block, None] + costs[:, block].T[None, :, :]).min(axis=1))
    return out


def _fixed_points(ahead: FloatArray, constant: FloatArray, matrix: FloatArray) -> FloatArray:
    """(B, n): for each of B points, the solution V of V = min(ahead, constant + matrix @ V).

    ``matrix`` is non-negative with row sums below 1 (p_unknown (1 - f) of a look in place),
    so each map is monotone and a contraction with one fixed point. Policy iteration starts
    from "no look in place" (V = ahead, an upper bound), looks in place where that is cheaper
    under the current V and solves that choice's linear equations exactly; each step lowers V
    and it stops when no choice changes (a handful of steps), exact to rounding.
    """
    value = ahead.copy()
    chosen = np.zeros(ahead.shape, dtype=bool)
    slack = 1e-12 * float(np.max(np.abs(ahead)))
    identity = np.eye(ahead.shape[1])
    for _ in range(_MAX_POLICY_STEPS):
        again = constant + np.einsum("bij,bj->bi", matrix, value)
        # Keep a choice unless the other is better by more than rounding (no cycling on ties).
        better = np.where(chosen, again <= ahead + slack, again < ahead - slack)
        if np.array_equal(better, chosen) and chosen.any():
            break
        if not better.any():
            return value
        chosen = better
        system = identity[None] - chosen[..., None] * matrix
        rhs = np.where(chosen, constant, ahead)
        value = np.linalg.solve(system, rhs[..., None])[..., 0]
    return np.minimum(value, ahead)
