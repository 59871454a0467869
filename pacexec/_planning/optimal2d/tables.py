"""The tables of the one-gate 2-D programme and how a look reads them (:class:`LookTables`).

The tables V(P, m, u) hold the optimal expected cost of an unknown state at look point m with
precision P and normalised mean u; this module holds them, the grids, and the expected cost of
every look from any state (:meth:`LookTables.look_costs`). Filling them is
:class:`~.policy.OptimalPolicy2D`'s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import ndtr, ndtri

from ..._model.world import Belief, check_belief
from ..optimal.resolution import Resolution
from .problem import GateProblem

__all__ = ["LookTables"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
BoolArray = NDArray[np.bool_]

#: Keeps Gauss-Legendre points off probability 0 and 1 when the unknown outcome is impossible.
_Q_FLOOR = 1e-300
_Q_CEIL = 1.0 - 2.0**-53
#: Looks evaluated together in one block (bounds the temporary arrays).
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


class LookTables:
    """The grids and tables of the one-gate DP, and the expected cost of a look from any state.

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
        resolution: Resolution,
        *,
        detour_now: bool = True,
    ) -> None:
        check_belief(belief)
        if not belief.sigma > 0.0:
            raise ValueError(f"the root belief needs sigma > 0; got {belief.sigma}")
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

    # -- the grids and the reading of the tables ------------------------------------------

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
