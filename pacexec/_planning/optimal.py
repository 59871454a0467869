"""The optimal reference: the expected cost of the optimal plan with zero planning time.

Model page section 6 asks for "the expected cost of the optimal plan with zero planning time
(dynamic programming over position x belief), which no scheduler can beat". This module computes
it for the continuous Gaussian belief (no K-bin discretisation), so the K-bin planner's exhausted
plans can be measured against it.

The decision problem
--------------------
The robot stands at ``position`` with belief N(mu, sigma^2). It picks a grid point x_j at or
ahead of it, travels there and observes ((x_j - position) / v_max + t_obs). The classification
is then passable (cost pass(x_j)), impassable (cost detour(x_j)) or unknown; on unknown the robot
is at x_j with the posterior and picks again, at x_j itself or ahead (see below). Observing at
x* is exact, so x* never leaves the state unknown; choosing x* is the feasible plan F. Costs are
those of :mod:`pacexec._world`: the robot acts on its classification and pays that
classification's outcome. A root belief that is already classified (|u| > k) is still observed
first, as every plan of the model does.

Decision on re-observing
------------------------
After an unknown outcome at x_i the next observation may be at any x_j with j >= i: looking
again where the robot stands is allowed. A real mission can do that: the executive starts a new
planning episode after "unknown", and the planner's root candidates are "the first observation
points on the grid at or ahead of the robot" (model page, section 2), so the mission may observe
again in place (the planner's expansions inside one plan look strictly ahead, but a mission
replans). A second look at x_i costs t_obs and no travel, measures afresh with the same noise
s(x_i) and adds precision 1/s(x_i)^2; near the impassable edge of the band (u near -k), where
going on costs the way there and back, it is often the best move. With this the DP's value is
the optimum over everything a mission can do, so no scheduler can beat it (up to the
resolution's error). ``reobserve=False`` forbids it (every later look strictly ahead), the
reference as it was first written; it is kept for comparison and costs 0.03-0.9 % more on the
default worlds. The root may observe where it stands in both.

The method
----------
After observations the posterior precision P = 1/sigma^2 is the prior precision plus 1/s(x)^2
of every look; it does not depend on the measurements. Write the posterior mean as
u = (mu - W) / sigma: an unknown state has u in [-k, k], and observing at x_l from (P, u) gives
the new precision P' = P + 1/s_l^2 and, before the measurement, u' ~ N(rho u, rho^2 - 1) with
rho^2 = P'/P. (This is :func:`~pacexec._world.outcomes` and :func:`~pacexec._world.posterior`
written in u; the code calls those functions.) The continuation value of an unknown state is
therefore a function V_j(P, u) of the grid index j of the last observation, the precision and u
in the fixed band [-k, k] -- a grid in mu could not resolve the band once sigma is small.

- **Precision.** With P_b = 1/sigma_b^2 of the root belief, the precisions reachable at index
  j are P_b + (sum of m_i/s_i^2 over i <= j) with m_j >= 1 looks at x_j and m_i >= 0 at each
  earlier point (m_i <= 1 without re-observing: the subset sums). Looks in place make that set
  unbounded, so the tables reach up to the cap P_b + ``max_looks`` * (sum of 1/s_i^2, i <= j)
  (``max_looks`` looks at every point so far), and a look in place that would pass the cap is
  not offered (the policies that stay within it; raising ``max_looks`` from 4 to 16 changes
  the default worlds' costs by under 1e-5, and the policy's missions meet the cap in under
  1e-4 of their decisions). A state arriving from behind never passes the cap of its new index.
  Where the reachable set within the cap has at most ``n_precision`` members (the first index
  or two) its members are the nodes and the precision is exact; elsewhere the nodes are
  ``n_precision`` points evenly spaced in log P between P_b + 1/s_j^2 and the cap, and V is
  interpolated linearly in log P. The root's first observation always lands on a node.
- **u.** ``n_u`` evenly spaced nodes on [-k, k], linear interpolation.
- **The predictive integral.** The unknown outcome's expectation is an integral of V_l(P', u')
  over the truncated predictive z in [z_lo, z_hi]. It is taken in probability space,
  q = Phi((z - mu) / pred_sd), with an ``n_quad``-point Gauss-Legendre rule on
  [Phi(a), Phi(b)], so narrow and wide kernels are equally well resolved (the tail side is
  mirrored first so the probabilities keep full relative precision).
- **Backward induction** over the grid index (x* needs no table; it is exact), vectorised over
  all (precision, u) nodes and quadrature points of one index at a time: first the best look
  strictly ahead, from the finished tables of later indices; then the look in place, which
  maps P to P + 1/s_j^2 at the same index and so reads only higher precisions of the same
  table. The rows are solved from the highest precision down. A row whose target lies at or
  beyond the next node needs one evaluation; a row whose target falls inside its own cell of
  the log grid also reads itself (weight 1 - f), and is solved as the fixed point of
  V = min(ahead, b + A V) by iteration from V = ahead: the map is monotone and a contraction
  (the rows of A sum to p_unknown * (1 - f) < 1, as a noisy look classifies with positive
  probability), and ahead is an upper bound of the fixed point, so the iterates decrease to it
  geometrically (stopped at 1e-13 relative). The root is solved exactly at its own belief and
  position, which may lie between grid points.

:class:`OptimalPolicy` holds the tables; its one-step look-ahead (:meth:`OptimalPolicy.
next_index`) is the DP's policy, looks in place included, and :func:`simulate_missions` runs it
as seeded Monte Carlo missions with sampled widths and measurements.

Resolution and accuracy
-----------------------
Work is O(n_grid^2 * n_precision * n_u * n_quad) plus the looks in place (small). The default
:class:`Resolution` (n_u=97, n_precision=8, n_quad=24, max_looks=4) solves the default 21-point
world in 0.2-0.35 s. For p_passable in {0.1, 0.25, 0.4, 0.8} it agrees with a solve at 4x every
grid and reach to within 2.2e-5 relative (the target is 1e-3); the error is second order in the
u spacing and in 1/n_quad, and the precision grid and reach contribute about 1e-5. One million
seeded Monte Carlo missions of the policy per world agree with the DP value within their 99 %
confidence intervals (half-width 0.05-0.14 % plain; with the true passability as a control
variate, 0.01-0.03 %; |z| <= 2.0), and exact recursion agrees to 1e-4 on 3-point grids with
looks in place and on 4- and 5-point grids strictly ahead (``benchmarks/optimal_convergence.py``,
``tests/test_optimal.py``). :attr:`OptimalResult.error_estimate` is the relative change from a
solve at half the resolution (``max_looks`` halved too), a conservative error estimate (about
1e-5-3e-4 for the default worlds). Worlds with cheap looks (small t_obs against the travel) may
want many looks in place; there a binding cap shows in ``error_estimate``, and a larger
``max_looks`` (with a larger ``n_precision``) is needed.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import ndtr, ndtri

from .._model.world import (
    Belief,
    World,
    detour_cost,
    feasible_cost,
    outcomes,
    pass_cost,
    posterior,
    prob_passable,
    vision_sigma,
)

__all__ = [
    "OptimalPolicy",
    "OptimalResult",
    "PolicyMissions",
    "Resolution",
    "optimal_plan",
    "optimal_summary",
    "simulate_missions",
    "simulate_policy",
    "solve_optimal",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

#: Positions within this distance [m] of a grid point count as being on it.
_GRID_TOLERANCE = 1e-9
#: Keeps Gauss-Legendre points off probability 0 and 1 when the unknown outcome is impossible.
_Q_FLOOR = 1e-300
_Q_CEIL = 1.0 - 2.0**-53
#: Relative slack of the precision reach (``Resolution.max_looks``): sums of 1/s^2 that equal
#: it in exact arithmetic must not fall on different sides in the tables and in the policy.
_CAP_TOLERANCE = 1e-9
#: Steps of the policy iteration of a table row whose look in place reads the row itself
#: (:func:`_fixed_point`); it settles in a handful.
_MAX_POLICY_STEPS = 100


@dataclass(frozen=True, slots=True)
class Resolution:
    """Grid sizes of the dynamic programme (see the module docstring for their roles)."""

    n_u: int = 97
    """Nodes of the normalised posterior mean u = (mu - W) / sigma on [-k, k]."""
    n_precision: int = 8
    """Posterior-precision nodes per grid index (exact where the reachable set is this small)."""
    n_quad: int = 24
    """Gauss-Legendre points of the integral over the unknown outcome's measurements."""
    max_looks: int = 4
    """Reach of the precision grid when re-observing: at grid index j it covers every precision
    up to P_b + max_looks * (sum of 1/s_l^2 over l <= j), i.e. ``max_looks`` looks at every
    point up to x_j; a look in place that would go beyond is not offered."""

    def __post_init__(self) -> None:
        if self.n_u < 3 or self.n_precision < 2 or self.n_quad < 2 or self.max_looks < 1:
            raise ValueError(
                "Resolution needs n_u >= 3, n_precision >= 2, n_quad >= 2 and max_looks >= 1; "
                f"got n_u={self.n_u}, n_precision={self.n_precision}, n_quad={self.n_quad}, "
                f"max_looks={self.max_looks}"
            )

    def scaled(self, factor: float) -> Resolution:
        """This resolution with every grid refined (factor > 1) or coarsened (< 1) by ``factor``.

        Node spacings scale by 1/factor: ``n_u - 1`` and ``n_precision - 1`` intervals and
        ``n_quad`` points scale by ``factor`` (rounded, kept at their minimums).
        """
        if not factor > 0.0:
            raise ValueError(f"factor must be positive; got {factor}")
        return Resolution(
            n_u=max(3, round((self.n_u - 1) * factor) + 1),
            n_precision=max(2, round((self.n_precision - 1) * factor) + 1),
            n_quad=max(2, round(self.n_quad * factor)),
            max_looks=max(1, round(self.max_looks * factor)),
        )

    def to_dict(self) -> dict[str, int]:
        """The four sizes by name."""
        return {
            "n_u": self.n_u,
            "n_precision": self.n_precision,
            "n_quad": self.n_quad,
            "max_looks": self.max_looks,
        }


def _unique(values: FloatArray) -> FloatArray:
    """Sorted ``values`` without near-duplicates (log spacing under 1e-12)."""
    ordered = np.sort(values)
    keep = np.concatenate([[True], np.diff(np.log(ordered)) > 1e-12])
    result: FloatArray = ordered[keep]
    return result


def _fixed_point(ahead: FloatArray, constant: FloatArray, matrix: FloatArray) -> FloatArray:
    """The solution V of V = min(ahead, constant + matrix @ V), by policy iteration.

    ``matrix`` is non-negative with row sums below 1, so the map is monotone and a contraction
    in the max norm and has one fixed point. Policy iteration starts from "never look in
    place" (V = ahead, an upper bound), looks in place where that is cheaper under the current
    V, and solves the linear equations of that choice exactly; each step lowers V, and it
    stops when the choice repeats (a handful of steps), exact to rounding.
    """
    value = ahead
    chosen = np.zeros(ahead.shape, dtype=bool)
    slack = 1e-12 * float(np.max(np.abs(ahead)))
    for _ in range(_MAX_POLICY_STEPS):
        again = constant + matrix @ value
        # Keep a choice unless the other is better by more than rounding (no cycling on ties).
        improved = np.where(chosen, again <= ahead + slack, again < ahead - slack)
        if np.array_equal(improved, chosen):
            result: FloatArray = np.minimum(value, again)
            return result
        chosen = improved
        value = ahead.copy()
        inner = matrix[np.ix_(chosen, chosen)]
        rhs = constant[chosen] + matrix[np.ix_(chosen, ~chosen)] @ ahead[~chosen]
        value[chosen] = np.linalg.solve(np.eye(inner.shape[0]) - inner, rhs)
    raise RuntimeError("policy iteration of a look in place did not settle")  # pragma: no cover


def _check_belief(belief: Belief) -> None:
    if not (math.isfinite(belief.mu) and math.isfinite(belief.sigma) and belief.sigma > 0.0):
        raise ValueError(f"the belief needs a finite mu and a positive sigma; got {belief}")


class OptimalPolicy:
    """The solved dynamic programme for one world and root belief, and its policy.

    The tables hold V_j(P, u), the optimal expected cost from an unknown state just after
    observing at grid index j with posterior precision P and normalised mean u, for the
    precisions reachable from ``belief`` (states off those precisions are clamped to the
    nearest reachable range). With ``reobserve`` (the default) the state may look again at
    x_j; without it every later look is strictly ahead (the reference as it was before
    re-observing was allowed, kept for comparison). Build one with :func:`solve_optimal`.
    """

    __slots__ = (
        "_caps",
        "_gl_nodes",
        "_gl_weights",
        "_grid",
        "_log_precision",
        "_noise",
        "_tables",
        "belief",
        "reobserve",
        "resolution",
        "world",
    )

    def __init__(
        self, world: World, belief: Belief, resolution: Resolution, *, reobserve: bool = True
    ) -> None:
        _check_belief(belief)
        self.world = world
        self.belief = belief
        self.resolution = resolution
        self.reobserve = reobserve
        self._grid: FloatArray = world.grid
        self._noise: FloatArray = vision_sigma(world, self._grid)
        nodes, weights = np.polynomial.legendre.leggauss(resolution.n_quad)
        self._gl_nodes: FloatArray = (nodes + 1.0) / 2.0
        self._gl_weights: FloatArray = weights / 2.0
        self._caps: FloatArray = np.full(world.n_grid, math.inf)
        self._log_precision: list[FloatArray] = self._precision_nodes()
        self._tables: list[FloatArray] = [np.empty((0, 0))] * world.n_grid
        self._solve()

    # -- construction ----------------------------------------------------------------------

    def _precision_nodes(self) -> list[FloatArray]:
        """log P nodes per grid index: the exact reachable set if small, else a log-even grid.

        Also fills ``_caps``: the largest precision a state at each index may reach.
        """
        prior_precision = 1.0 / self.belief.sigma**2
        looks = self.resolution.max_looks if self.reobserve else 1
        n_nodes = self.resolution.n_precision
        result: list[FloatArray] = []
        # The exact precisions a state may carry when it arrives at index j (None once the
        # reachable sets grow beyond n_precision: they never shrink again).
        arrivals: FloatArray | None = np.array([prior_precision])
        total = 0.0  # sum of 1/s_l^2 over the noisy points up to index j
        for j, s in enumerate(self._noise):
            if s == 0.0:
                result.append(np.empty(0))
                continue
            increment = 1.0 / s**2
            total += increment
            cap = prior_precision + looks * total
            self._caps[j] = cap
            if arrivals is not None:
                reach = self._reachable(arrivals, increment, cap)
                if reach is not None:
                    result.append(np.log(reach))
                    arrivals = _unique(np.concatenate([arrivals, reach]))
                    continue
                arrivals = None
            low = prior_precision + increment
            result.append(np.linspace(math.log(low), math.log(cap), n_nodes))
        return result

    def _reachable(self, arrivals: FloatArray, increment: float, cap: float) -> FloatArray | None:
        """Precisions after one or (re-observing) more looks of precision ``increment`` from
        ``arrivals``, up to ``cap``; None when there are more than ``n_precision``."""
        limit = self.resolution.n_precision
        if not self.reobserve:
            reach = _unique(arrivals + increment)
            return reach if reach.size <= limit else None
        counts = np.floor((cap * (1.0 + _CAP_TOLERANCE) - arrivals) / increment).astype(np.intp)
        if counts.sum() > limit:
            return None
        reach = _unique(
            np.concatenate(
                [a + increment * np.arange(1, n + 1) for a, n in zip(arrivals, counts, strict=True)]
            )
        )
        return reach if reach.size <= limit else None

    def _solve(self) -> None:
        world = self.world
        u_nodes = np.linspace(-world.k, world.k, self.resolution.n_u)
        for j in range(world.n_grid - 2, -1, -1):
            if self._noise[j] == 0.0:
                continue  # an exact observation never leaves the state unknown
            sigma = np.exp(-0.5 * self._log_precision[j])
            mu = world.robot_width + u_nodes[None, :] * sigma[:, None]
            sig = np.broadcast_to(sigma[:, None], mu.shape)
            x = float(self._grid[j])
            ahead = self._action_costs(x, j + 1, mu.ravel(), sig.ravel()).min(axis=1)
            self._tables[j] = ahead.reshape(mu.shape)
            if self.reobserve:
                self._solve_in_place(j, self._tables[j].copy(), mu, sig)

    def _solve_in_place(self, j: int, ahead: FloatArray, mu: FloatArray, sigma: FloatArray) -> None:
        """Add the look in place at index ``j`` to its table, which holds ``ahead`` on entry.

        A look in place maps precision P to P + 1/s_j^2 at the same index, so the rows are
        solved from the highest precision down. A row whose target lies at or above the next
        node reads only rows already final: one evaluation. A row whose target falls short of
        the next node (a log-grid cell wider than the increment) reads itself too, with weight
        1 - f (f the target's interpolation weight on the next node): there V = min(ahead,
        b + A V) with b and the (n_u, n_u) matrix A fixed (:func:`_fixed_point`).
        """
        table = self._tables[j]
        precision = np.exp(self._log_precision[j])
        increment = 1.0 / float(self._noise[j]) ** 2
        cap = float(self._caps[j]) * (1.0 + _CAP_TOLERANCE)
        x = float(self._grid[j])
        for row in range(precision.size - 1, -1, -1):
            target = precision[row] + increment
            if target > cap:
                continue  # beyond the grid's reach: no look in place (only ahead)
            if row + 1 == precision.size or target >= precision[row + 1] * (1.0 - 1e-12):
                table[row] = np.minimum(ahead[row], self._candidate_cost(x, j, mu[row], sigma[row]))
                continue
            base, p_unknown, _, u1 = self._unknown_kernel(x, j, mu[row], sigma[row])
            fp = math.log(target / precision[row]) / math.log(precision[row + 1] / precision[row])
            n_u = table.shape[1]
            k = self.world.k
            position = (np.clip(u1, -k, k) + k) * ((n_u - 1) / (2.0 * k))
            i0 = np.clip(np.floor(position).astype(np.intp), 0, n_u - 2)
            fu = position - i0
            weight = p_unknown[:, None] * self._gl_weights
            nodes = np.arange(n_u)[:, None]
            matrix = np.zeros((n_u, n_u))
            np.add.at(matrix, (np.broadcast_to(nodes, i0.shape), i0), weight * (1.0 - fu))
            np.add.at(matrix, (np.broadcast_to(nodes, i0.shape), i0 + 1), weight * fu)
            upper = table[row + 1]
            constant = base + fp * ((upper[i0] * (1.0 - fu) + upper[i0 + 1] * fu) * weight).sum(
                axis=1
            )
            matrix *= 1.0 - fp
            table[row] = _fixed_point(ahead[row], constant, matrix)

    # -- evaluation ------------------------------------------------------------------------

    def _interpolate(self, index: int, precision: FloatArray, u: FloatArray) -> FloatArray:
        """V_index at precisions ``precision`` (n,) and normalised means ``u`` (n, m)."""
        nodes = self._log_precision[index]
        table = self._tables[index]
        n_u = table.shape[1]
        if nodes.size == 1:
            p0 = np.zeros(precision.shape, dtype=np.intp)
            fp = np.zeros(precision.shape)
        else:
            logp = np.clip(np.log(precision), nodes[0], nodes[-1])
            p0 = np.clip(np.searchsorted(nodes, logp) - 1, 0, nodes.size - 2)
            fp = (logp - nodes[p0]) / (nodes[p0 + 1] - nodes[p0])
        k = self.world.k
        position = (np.clip(u, -k, k) + k) * ((n_u - 1) / (2.0 * k))
        i0 = np.clip(np.floor(position).astype(np.intp), 0, n_u - 2)
        fu = position - i0
        flat = table.ravel()
        cell = (p0 * n_u)[:, None] + i0
        step = (np.minimum(p0 + 1, nodes.size - 1) - p0)[:, None] * n_u
        low = flat.take(cell)
        low += (flat.take(cell + 1) - low) * fu
        high = flat.take(cell + step)
        high += (flat.take(cell + step + 1) - high) * fu
        result: FloatArray = low + (high - low) * fp[:, None]
        return result

    def _unknown_kernel(
        self, origin: float, index: int, mu: FloatArray, sigma: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Observing next at noisy grid ``index``: (decided cost, p_unknown, P', u' nodes).

        The decided cost is the travel, the look and the decided outcomes' costs; the unknown
        outcome's posteriors have precision P' (n,) and normalised means u' (n, n_quad), the
        quadrature nodes of the integral over z in [z_lo, z_hi], taken in probability space.
        """
        world = self.world
        x = float(self._grid[index])
        s = float(self._noise[index])
        out = outcomes(world, mu, sigma, x)
        cost: FloatArray = (
            (x - origin) / world.v_max
            + world.t_obs
            + out.p_pass * pass_cost(world, x)
            + out.p_imp * detour_cost(world, x)
        )
        # Mirror the interval onto the lower tail, where ndtr/ndtri keep their relative
        # precision.
        a = (out.z_lo - mu) / out.pred_sd
        b = (out.z_hi - mu) / out.pred_sd
        flip = (a + b) > 0.0
        c_lo = ndtr(np.where(flip, -b, a))
        c_hi = ndtr(np.where(flip, -a, b))
        p_unknown: FloatArray = np.maximum(c_hi - c_lo, 0.0)
        q = np.clip(c_lo[:, None] + p_unknown[:, None] * self._gl_nodes, _Q_FLOOR, _Q_CEIL)
        t = ndtri(q)
        # The posterior mean is affine in z = mu + pred_sd * t, so u1 = (mu1 - W)/s1 is affine
        # in t; take its coefficients from two posteriors rather than one per point.
        centre, s1 = posterior(mu, sigma, mu, s)
        slope = (posterior(mu, sigma, mu + out.pred_sd, s)[0] - centre) / s1
        slope = np.where(flip, -slope, slope)
        u1: FloatArray = ((centre - world.robot_width) / s1)[:, None] + slope[:, None] * t
        return cost, p_unknown, 1.0 / s1**2, u1

    def _candidate_cost(
        self, origin: float, index: int, mu: FloatArray, sigma: FloatArray
    ) -> FloatArray:
        """Expected cost of observing next at grid ``index`` and acting optimally afterwards."""
        world = self.world
        if self._noise[index] == 0.0:
            out = outcomes(world, mu, sigma, float(self._grid[index]))
            x = float(self._grid[index])
            exact: FloatArray = (
                (x - origin) / world.v_max
                + world.t_obs
                + out.p_pass * pass_cost(world, x)
                + out.p_imp * detour_cost(world, x)
            )
            return exact
        cost, p_unknown, precision, u1 = self._unknown_kernel(origin, index, mu, sigma)
        continuation: FloatArray = self._interpolate(index, precision, u1) @ self._gl_weights
        total: FloatArray = cost + p_unknown * continuation
        return total

    def _action_costs(
        self, origin: float, first: int, mu: FloatArray, sigma: FloatArray
    ) -> FloatArray:
        """Costs (n, n_grid - first) of observing next at each grid index from ``first`` on."""
        columns = [
            self._candidate_cost(origin, index, mu, sigma)
            for index in range(first, self.world.n_grid)
        ]
        return np.stack(columns, axis=1)

    def _next_costs(self, index: int, mu: ArrayLike, sigma: ArrayLike) -> tuple[int, FloatArray]:
        """(first option, costs (..., options)) of the next look after unknown at ``index``.

        With ``reobserve`` the first option is ``index`` itself (a look in place), offered
        where the precision stays within the grid's reach (else its cost is inf).
        """
        if not 0 <= index < self.world.n_grid - 1:
            raise ValueError(
                f"index must lie in [0, {self.world.n_grid - 2}] (x* is exact); got {index}"
            )
        mu_a, sigma_a = np.broadcast_arrays(
            np.asarray(mu, dtype=np.float64), np.asarray(sigma, dtype=np.float64)
        )
        first = index if self.reobserve else index + 1
        costs = self._action_costs(float(self._grid[index]), first, mu_a.ravel(), sigma_a.ravel())
        if self.reobserve:
            target = 1.0 / sigma_a.ravel() ** 2 + 1.0 / float(self._noise[index]) ** 2
            allowed = target <= self._caps[index] * (1.0 + _CAP_TOLERANCE)
            costs[:, 0] = np.where(allowed, costs[:, 0], math.inf)
        return first, costs.reshape(*mu_a.shape, costs.shape[1])

    def first_candidate(self, position: float) -> int:
        """Index of the first grid point at or ahead of ``position`` (the root's candidates)."""
        world = self.world
        if not world.x0 - _GRID_TOLERANCE <= position <= world.x_star + _GRID_TOLERANCE:
            raise ValueError(
                f"position must lie in [x0, x_star] = [{world.x0}, {world.x_star}]; got {position}"
            )
        return int(np.searchsorted(self._grid, position - _GRID_TOLERANCE))

    def root_costs(self, position: float | None = None) -> tuple[int, FloatArray]:
        """(first candidate index, cost of observing first at each candidate from there on).

        Costs count from the robot at ``position`` (default x0) with the root belief.
        """
        origin = self.world.x0 if position is None else float(position)
        first = self.first_candidate(origin)
        mu = np.array([self.belief.mu])
        sigma = np.array([self.belief.sigma])
        return first, self._action_costs(origin, first, mu, sigma)[0]

    def first_index(self, position: float | None = None) -> int:
        """Grid index of the policy's first observation from ``position`` (default x0)."""
        first, costs = self.root_costs(position)
        return first + int(np.argmin(costs))

    def next_index(self, index: int, mu: ArrayLike, sigma: ArrayLike) -> IntArray:
        """The policy after an unknown outcome at grid ``index``: the next grid index to observe.

        ``mu`` and ``sigma`` (broadcast together) are posteriors. With ``reobserve`` the
        answer is ``index`` itself (look again where the robot stands) or any index ahead of
        it; without, it is strictly ahead.
        """
        first, costs = self._next_costs(index, mu, sigma)
        chosen: IntArray = first + np.argmin(costs, axis=-1)
        return chosen

    def next_observation(self, index: int, mu: ArrayLike, sigma: ArrayLike) -> FloatArray:
        """Like :meth:`next_index`, as positions [m] on the candidate grid (``grid[index]``
        itself for a look in place)."""
        result: FloatArray = self._grid[self.next_index(index, mu, sigma)]
        return result

    def value(self, index: int, mu: ArrayLike, sigma: ArrayLike) -> FloatArray:
        """Optimal expected cost from an unknown state after observing at grid ``index``.

        Computed by one look-ahead over the tables (not by interpolating V itself), so it is
        the cost :meth:`next_index` minimises.
        """
        result: FloatArray = self._next_costs(index, mu, sigma)[1].min(axis=-1)
        return result


def solve_optimal(
    world: World,
    *,
    belief: Belief | None = None,
    resolution: Resolution | None = None,
    reobserve: bool = True,
) -> OptimalPolicy:
    """Solve the dynamic programme for ``world`` from ``belief`` (default the prior).

    ``reobserve=False`` forbids looking again where the robot stands after an observation
    (the reference before that was allowed; its cost is an upper bound of the optimum).
    """
    return OptimalPolicy(
        world,
        world.prior if belief is None else belief,
        resolution or Resolution(),
        reobserve=reobserve,
    )


@dataclass(frozen=True, slots=True, kw_only=True)
class OptimalResult:
    """The optimal plan's expected cost from one robot position and belief."""

    optimal_cost: float
    """Expected time [s] of the optimal plan with zero planning time."""
    first_observation: float
    """The optimal plan's first observation point [m], on the candidate grid."""
    first_index: int
    """Its index in the candidate grid."""
    position: float
    """Robot position [m] from which the costs count."""
    belief: Belief
    """The robot's belief at the root."""
    candidates: tuple[float, ...]
    """The root's candidate first observation points: grid points at or ahead of the robot."""
    candidate_costs: tuple[float, ...]
    """Expected cost [s] of observing first at each candidate, then acting optimally."""
    feasible_cost: float
    """F at the root: go to x*, observe exactly, act (an upper bound of ``optimal_cost``)."""
    perfect_information_cost: float
    """p pass(x) + (1 - p) detour(x) at the root: knowing w for free (a lower bound)."""
    resolution: Resolution
    """The grid sizes used."""
    reobserve: bool
    """Whether a look in place after an observation was allowed (the true optimum) or not."""
    coarse_cost: float | None
    """The same cost at half the resolution (None when not computed)."""
    error_estimate: float | None
    """|optimal_cost - coarse_cost| / optimal_cost, a conservative relative error estimate."""

    def to_dict(self) -> dict[str, object]:
        """A JSON-ready dictionary of every field."""
        return {
            "optimal_cost": self.optimal_cost,
            "first_observation": self.first_observation,
            "first_index": self.first_index,
            "position": self.position,
            "belief": {"mu": self.belief.mu, "sigma": self.belief.sigma},
            "candidates": list(self.candidates),
            "candidate_costs": list(self.candidate_costs),
            "feasible_cost": self.feasible_cost,
            "perfect_information_cost": self.perfect_information_cost,
            "resolution": self.resolution.to_dict(),
            "reobserve": self.reobserve,
            "coarse_cost": self.coarse_cost,
            "error_estimate": self.error_estimate,
        }

    def to_json(self, *, indent: int | None = 2) -> str:
        """:meth:`to_dict` as JSON text."""
        return json.dumps(self.to_dict(), indent=indent)


def optimal_plan(
    world: World,
    *,
    belief: Belief | None = None,
    position: float | None = None,
    resolution: Resolution | None = None,
    estimate_error: bool = True,
    reobserve: bool = True,
) -> OptimalResult:
    """The optimal plan with zero planning time, from ``position`` (default x0) and ``belief``.

    ``belief`` defaults to the prior. With ``estimate_error`` the programme is solved again at
    half the resolution (about 1/8 of the work) to fill ``coarse_cost`` and ``error_estimate``.
    """
    root = world.prior if belief is None else belief
    origin = world.x0 if position is None else float(position)
    res = resolution or Resolution()
    policy = OptimalPolicy(world, root, res, reobserve=reobserve)
    first, costs = policy.root_costs(origin)
    best = int(np.argmin(costs))
    cost = float(costs[best])
    coarse: float | None = None
    error: float | None = None
    if estimate_error:
        half = OptimalPolicy(world, root, res.scaled(0.5), reobserve=reobserve)
        coarse = float(half.root_costs(origin)[1].min())
        error = abs(cost - coarse) / cost
    p = float(prob_passable(world, root.mu, root.sigma))
    informed = p * float(pass_cost(world, origin)) + (1.0 - p) * float(detour_cost(world, origin))
    grid = world.grid
    return OptimalResult(
        optimal_cost=cost,
        first_observation=float(grid[first + best]),
        first_index=first + best,
        position=origin,
        belief=root,
        candidates=tuple(float(x) for x in grid[first:]),
        candidate_costs=tuple(float(c) for c in costs),
        feasible_cost=float(feasible_cost(world, origin, p)),
        perfect_information_cost=informed,
        resolution=res,
        reobserve=reobserve,
        coarse_cost=coarse,
        error_estimate=error,
    )


def optimal_summary(world: World) -> dict[str, object]:
    """What ``python -m pacexec optimal SCENARIO`` prints: :meth:`OptimalResult.to_dict`."""
    return optimal_plan(world).to_dict()


@dataclass(frozen=True, slots=True)
class PolicyMissions:
    """Seeded Monte Carlo missions of a policy (:func:`simulate_missions`), one entry each."""

    costs: FloatArray
    """Mission time [s]."""
    looks: IntArray
    """Observations made, the last (decisive) one included."""
    in_place: IntArray
    """Of those, looks in place: again at the grid point of the previous observation."""


def simulate_policy(
    policy: OptimalPolicy,
    rng: np.random.Generator,
    n_missions: int,
    *,
    position: float | None = None,
    widths: ArrayLike | None = None,
    true_outcomes: bool = False,
) -> FloatArray:
    """Costs [s] of ``n_missions`` simulated missions following ``policy`` from ``position``.

    The costs of :func:`simulate_missions` (same arguments, same random stream): after an
    unknown outcome at x_i a mission looks next at x_i again (with ``policy.reobserve``) or
    ahead, as the policy chooses.
    """
    return simulate_missions(
        policy, rng, n_missions, position=position, widths=widths, true_outcomes=true_outcomes
    ).costs


def simulate_missions(
    policy: OptimalPolicy,
    rng: np.random.Generator,
    n_missions: int,
    *,
    position: float | None = None,
    widths: ArrayLike | None = None,
    true_outcomes: bool = False,
) -> PolicyMissions:
    """``n_missions`` simulated missions following ``policy`` from ``position``.

    Each mission samples the width w from the policy's root belief (or takes it from
    ``widths``, one per mission, for a caller that wants control variates or fixed gates);
    an observation at x returns
    z = w + e with e ~ N(0, s(x)^2) (exact at x*); the robot updates its posterior, classifies
    it (passable if mu1 - k s1 > W, impassable if mu1 + k s1 < W) and pays pass(x) or
    detour(x) on a decision, else moves to the policy's next point: with ``policy.reobserve``
    that may be the point where it stands (a look in place: no travel, another t_obs and a
    fresh measurement), else it is strictly ahead. Costs follow the model: the
    classification's outcome is paid, and the mean estimates the policy's expected cost.
    With ``true_outcomes`` the true width decides instead, as in a simulated mission (model
    page, section 1): a robot that wrongly classified "passable" drives to the gate, finds it
    too narrow and detours from there; that mean is not what the DP minimises.
    """
    world = policy.world
    grid = world.grid
    origin = world.x0 if position is None else float(position)
    first = policy.first_index(origin)
    width = world.robot_width
    if widths is None:
        w = rng.normal(policy.belief.mu, policy.belief.sigma, n_missions)
    else:
        w = np.asarray(widths, dtype=np.float64)
        if w.shape != (n_missions,):
            raise ValueError(f"widths must have shape ({n_missions},); got {w.shape}")
    total = np.full(n_missions, (grid[first] - origin) / world.v_max)
    looks = np.zeros(n_missions, dtype=np.intp)
    in_place = np.zeros(n_missions, dtype=np.intp)
    index = np.full(n_missions, first, dtype=np.intp)
    mu = np.full(n_missions, policy.belief.mu)
    sigma = np.full(n_missions, policy.belief.sigma)
    active = np.arange(n_missions)
    while active.size:
        x = grid[index[active]]
        s = vision_sigma(world, x)
        z = w[active] + s * rng.standard_normal(active.size)
        mu1, s1 = posterior(mu[active], sigma[active], z, s)
        total[active] += world.t_obs
        looks[active] += 1
        passable = mu1 - world.k * s1 > width
        impassable = mu1 + world.k * s1 < width
        total[active[passable]] += pass_cost(world, x[passable])
        if true_outcomes:
            # Drive on to the gate instead of through it, then detour from there.
            wrong = active[passable][w[active[passable]] <= width]
            total[wrong] += detour_cost(world, world.x_gate) - pass_cost(world, world.x_gate)
        total[active[impassable]] += detour_cost(world, x[impassable])
        unknown = ~(passable | impassable)
        active, mu1, s1 = active[unknown], mu1[unknown], s1[unknown]
        mu[active], sigma[active] = mu1, s1
        current = index[active]
        for here in np.unique(current):
            group = current == here
            chosen = policy.next_index(int(here), mu1[group], s1[group])
            total[active[group]] += (grid[chosen] - grid[here]) / world.v_max
            in_place[active[group]] += chosen == here
            index[active[group]] = chosen
    return PolicyMissions(total, looks, in_place)
