"""The solved one-gate programme in 2-D (:class:`OptimalPolicy2D`): its tables and its policy.

The method is the package docstring's: tables V(P, m, u) over a log-even precision grid shared
by every look point m, solved from the highest precision down; a look whose new precision falls
inside the row's own cell reads the row itself, and that row is the fixed point of a monotone
contraction: sweeps from an upper bound, each solving every point's look in place exactly.
The grids and the reading of the tables are :mod:`.tables`'.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..._model.world import Belief
from ..optimal.policy import HALLWAY
from ..optimal.resolution import Resolution
from .problem import GateProblem
from .tables import LookTables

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

DEFAULT_RESOLUTION = Resolution(n_u=97, n_precision=61, n_quad=24, max_looks=4)
"""The 2-D default: the 1-D reference's u nodes and quadrature; one precision grid serves every
look point, so it has more nodes than the 1-D tables (whose first rows are exact). See the
package docstring, "Accuracy and time"."""

#: The most work (n_precision x n_u x looks x (looks + n_quad)) one solve may take: a minute or
#: two (office at the default lattice is 1.2e8).
MAX_SOLVE_WORK = 1e9
#: Work done per second, about, for messages (benchmarks/optimal2d.py: office at 0.5 m, 1.2e8,
#: takes 5 s with the hallway now and 20 s without on a loaded core).
WORK_PER_SECOND = 1e7

#: Value iteration of a row that reads itself stops when no value moves by more than this
#: (relative to the row's largest value) ...
_VALUE_TOLERANCE = 1e-13
#: ... or after this many sweeps (each solves the looks in place exactly; what is left is the
#: coupling between points, which settles in a few).
_MAX_SWEEPS = 2000
#: Policy-iteration steps of the looks in place of one row (:func:`_fixed_points`).
_MAX_POLICY_STEPS = 100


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


class OptimalPolicy2D(LookTables):
    """The one-gate DP solved: its tables filled, and its policy, from the robot at any point
    with ``belief`` (see :class:`~.tables.LookTables` for the grids and ``detour_now``)."""

    __slots__ = ()

    def __init__(
        self,
        problem: GateProblem,
        belief: Belief,
        resolution: Resolution = DEFAULT_RESOLUTION,
        *,
        detour_now: bool = True,
    ) -> None:
        check_solvable(problem.n_looks, resolution)
        super().__init__(problem, belief, resolution, detour_now=detour_now)
        self._solve()

    # -- construction ----------------------------------------------------------------------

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
