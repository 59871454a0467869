"""The solved dynamic programme (:class:`OptimalPolicy`): its tables, its policy, its values.

The method is the package docstring's: backward induction over the grid index on tables
V_j(P, u) of the unknown states, the look in place solved as a fixed point per table row.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import ndtr, ndtri

from ..._model.world import (
    POSITION_TOLERANCE,
    Belief,
    World,
    check_belief,
    check_on_corridor,
    detour_cost,
    look_cost,
    outcomes,
    posterior,
    vision_sigma,
)
from ..settings import PlannerSettings
from .limits import MAX_SOLVE_WORK, SIGMA_FLOOR, SIGMA_FLOOR_U, check_width, check_work
from .precision import CAP_TOLERANCE, precision_nodes
from .resolution import Resolution

__all__ = ["HALLWAY", "OptimalPolicy", "solve_optimal"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

HALLWAY = -1
"""The index :meth:`OptimalPolicy.first_index` and :meth:`OptimalPolicy.next_index` return for
"take the hallway from where the robot stands, without looking" (docs/model.md section 10; only
when ``world.detour_now``). It is not a grid index: ``grid[HALLWAY]`` would silently be x*, so
test for it (``index == HALLWAY``) or use :meth:`OptimalPolicy.next_observation`, which gives
NaN there."""

#: Keeps Gauss-Legendre points off probability 0 and 1 when the unknown outcome is impossible.
_Q_FLOOR = 1e-300
_Q_CEIL = 1.0 - 2.0**-53
#: Steps of the policy iteration of a table row whose look in place reads the row itself
#: (:func:`_fixed_point`); it settles in a handful.
_MAX_POLICY_STEPS = 100


def _solvable_root(world: World, belief: Belief) -> Belief:
    """``belief``, or the belief of the same u at :data:`SIGMA_FLOOR` if it is narrower."""
    floor = SIGMA_FLOOR * max(1.0, abs(world.robot_width))
    if belief.sigma >= floor:
        return belief
    u = (belief.mu - world.robot_width) / belief.sigma
    u = min(max(u, -SIGMA_FLOOR_U), SIGMA_FLOOR_U)
    return Belief(world.robot_width + u * floor, floor)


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


def _interpolate(
    nodes: FloatArray, table: FloatArray, k: float, precision: FloatArray, u: FloatArray
) -> FloatArray:
    """A table V(P, u) on log-precision ``nodes`` x n_u nodes of [-k, k], interpolated
    linearly at precisions ``precision`` (n,) and normalised means ``u`` (n, m)."""
    n_u = table.shape[1]
    if nodes.size == 1:
        p0 = np.zeros(precision.shape, dtype=np.intp)
        fp = np.zeros(precision.shape)
    else:
        logp = np.clip(np.log(precision), nodes[0], nodes[-1])
        p0 = np.clip(np.searchsorted(nodes, logp) - 1, 0, nodes.size - 2)
        # Nodes one apart in log P can be equal in floating point when the prior is far
        # more precise than any look (sigma0 of 1e-9 m): such a cell has no width to
        # interpolate across (0 / 0), and its lower node is the value.
        span = nodes[p0 + 1] - nodes[p0]
        fp = np.divide(logp - nodes[p0], span, out=np.zeros(precision.shape), where=span > 0.0)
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


class OptimalPolicy:
    """The solved dynamic programme for one world and root belief, and its policy.

    The tables hold V_j(P, u), the optimal expected cost from an unknown state just after
    observing at grid index j with posterior precision P and normalised mean u (the hallway
    from x_j among its options when ``world.detour_now``), for the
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
        "_root",
        "_tables",
        "belief",
        "reobserve",
        "resolution",
        "settings",
        "world",
    )

    def __init__(
        self,
        world: World,
        belief: Belief,
        resolution: Resolution,
        *,
        reobserve: bool = True,
        settings: PlannerSettings | None = None,
    ) -> None:
        check_belief(belief)
        self.settings = PlannerSettings() if settings is None else settings
        self.settings.check(world)  # the noise of every grid point must be a usable number
        check_width(belief)  # its precision 1/sigma^2 must be a number
        self.world = world
        self.belief = belief
        self._root = _solvable_root(world, belief)
        self.resolution = resolution
        self.reobserve = reobserve
        self._grid: FloatArray = self.settings.grid(world)
        self._grid.flags.writeable = False
        self._noise: FloatArray = vision_sigma(world, self._grid)
        nodes, weights = np.polynomial.legendre.leggauss(resolution.n_quad)
        self._gl_nodes: FloatArray = (nodes + 1.0) / 2.0
        self._gl_weights: FloatArray = weights / 2.0
        self._log_precision, self._caps = precision_nodes(
            self._noise, 1.0 / self._root.sigma**2, resolution, reobserve=reobserve
        )
        self._tables: list[FloatArray] = [np.empty((0, 0))] * self._grid.size
        self._solve()

    @property
    def grid(self) -> FloatArray:
        """The candidate observation points [m] (the planner's grid; read-only)."""
        return self._grid

    # -- construction ----------------------------------------------------------------------

    def _solve(self) -> None:
        world = self.world
        u_nodes = np.linspace(-world.k, world.k, self.resolution.n_u)
        for j in range(self._grid.size - 2, -1, -1):
            if self._noise[j] == 0.0:
                continue  # an exact observation never leaves the state unknown
            sigma = np.exp(-0.5 * self._log_precision[j])
            mu = world.robot_width + u_nodes[None, :] * sigma[:, None]
            sig = np.broadcast_to(sigma[:, None], mu.shape)
            x = float(self._grid[j])
            ahead = self._action_costs(x, j + 1, mu.ravel(), sig.ravel()).min(axis=1)
            if world.detour_now:
                # The hallway from x_j is one more option, a constant of the state: every later
                # option (the look in place's fixed point too) is weighed against it.
                ahead = np.minimum(ahead, self.hallway_cost(x))
            self._tables[j] = ahead.reshape(mu.shape)
            if self.reobserve:
                self._solve_in_place(j, self._tables[j].copy(), mu, sig)

    def _solve_in_place(self, j: int, ahead: FloatArray, mu: FloatArray, sigma: FloatArray) -> None:
        """Add the look in place at index ``j`` to its table, which holds ``ahead`` on entry
        (the best look strictly ahead, or the hallway from x_j when that is cheaper).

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
        cap = float(self._caps[j]) * (1.0 + CAP_TOLERANCE)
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
        cost = look_cost(world, origin, x, out.p_pass, out.p_imp)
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
            return look_cost(world, origin, x, out.p_pass, out.p_imp)
        cost, p_unknown, precision, u1 = self._unknown_kernel(origin, index, mu, sigma)
        values = _interpolate(
            self._log_precision[index], self._tables[index], self.world.k, precision, u1
        )
        continuation: FloatArray = values @ self._gl_weights
        total: FloatArray = cost + p_unknown * continuation
        return total

    def _action_costs(
        self, origin: float, first: int, mu: FloatArray, sigma: FloatArray
    ) -> FloatArray:
        """Costs (n, n_grid - first) of observing next at each grid index from ``first`` on."""
        columns = [
            self._candidate_cost(origin, index, mu, sigma)
            for index in range(first, self._grid.size)
        ]
        return np.stack(columns, axis=1)

    def hallway_cost(self, position: float) -> float:
        """detour(position): the hallway from ``position`` without looking; inf when the
        world forbids it (``world.detour_now`` false, the paper's forced look)."""
        if not self.world.detour_now:
            return math.inf
        return float(detour_cost(self.world, position))

    def _next_costs(self, index: int, mu: ArrayLike, sigma: ArrayLike) -> tuple[int, FloatArray]:
        """(first option, costs (..., options)) of the next look after unknown at ``index``.

        With ``reobserve`` the first option is ``index`` itself (a look in place), offered
        where the precision stays within the grid's reach (else its cost is inf). The hallway
        is not among the columns (it is :meth:`hallway_cost` of ``grid[index]``).
        """
        if not 0 <= index < self._grid.size - 1:
            raise ValueError(
                f"index must lie in [0, {self._grid.size - 2}] (x* is exact); got {index}"
            )
        mu_a, sigma_a = np.broadcast_arrays(
            np.asarray(mu, dtype=np.float64), np.asarray(sigma, dtype=np.float64)
        )
        first = index if self.reobserve else index + 1
        costs = self._action_costs(float(self._grid[index]), first, mu_a.ravel(), sigma_a.ravel())
        if self.reobserve:
            target = 1.0 / sigma_a.ravel() ** 2 + 1.0 / float(self._noise[index]) ** 2
            allowed = target <= self._caps[index] * (1.0 + CAP_TOLERANCE)
            costs[:, 0] = np.where(allowed, costs[:, 0], math.inf)
        return first, costs.reshape(*mu_a.shape, costs.shape[1])

    def first_candidate(self, position: float) -> int:
        """Index of the first grid point at or ahead of ``position`` (the root's candidates)."""
        check_on_corridor(self.world, position)
        return int(np.searchsorted(self._grid, position - POSITION_TOLERANCE))

    def root_costs(self, position: float | None = None) -> tuple[int, FloatArray]:
        """(first candidate index, cost of observing first at each candidate from there on).

        Costs count from the robot at ``position`` (default x0) with the root belief; after
        an unknown outcome each plan acts optimally, the hallway included when the world
        allows it. The hallway at once is not among them: it is :meth:`hallway_cost`, and
        :meth:`root_value` is the least of both.
        """
        origin = self.world.x0 if position is None else float(position)
        first = self.first_candidate(origin)
        mu = np.array([self._root.mu])
        sigma = np.array([self._root.sigma])
        return first, self._action_costs(origin, first, mu, sigma)[0]

    def root_value(self, position: float | None = None) -> float:
        """The optimal expected cost from ``position`` (default x0) with the root belief:
        the cheapest first look or, when ``world.detour_now``, the hallway at once."""
        origin = self.world.x0 if position is None else float(position)
        return min(self.hallway_cost(origin), float(self.root_costs(origin)[1].min()))

    def first_index(self, position: float | None = None) -> int:
        """Grid index of the policy's first observation from ``position`` (default x0), or
        :data:`HALLWAY` when taking the hallway at once is strictly cheaper than every look."""
        origin = self.world.x0 if position is None else float(position)
        first, costs = self.root_costs(origin)
        best = int(np.argmin(costs))
        if self.hallway_cost(origin) < costs[best]:
            return HALLWAY
        return first + best

    def next_index(self, index: int, mu: ArrayLike, sigma: ArrayLike) -> IntArray:
        """The policy after an unknown outcome at grid ``index``: the next grid index to
        observe, or :data:`HALLWAY`.

        ``mu`` and ``sigma`` (broadcast together) are posteriors. With ``reobserve`` the
        answer is ``index`` itself (look again where the robot stands) or any index ahead of
        it; without, it is strictly ahead. Where ``world.detour_now`` and the hallway from
        ``grid[index]`` is strictly cheaper than every look, it is :data:`HALLWAY` (-1, not a
        grid index: test for it before indexing the grid).
        """
        first, costs = self._next_costs(index, mu, sigma)
        chosen: IntArray = first + np.argmin(costs, axis=-1)
        if self.world.detour_now:
            hallway = self.hallway_cost(float(self._grid[index]))
            chosen = np.where(hallway < costs.min(axis=-1), HALLWAY, chosen)
        return chosen

    def next_observation(self, index: int, mu: ArrayLike, sigma: ArrayLike) -> FloatArray:
        """Like :meth:`next_index`, as positions [m] on the candidate grid (``grid[index]``
        itself for a look in place; NaN where the policy takes the hallway: no observation)."""
        chosen = self.next_index(index, mu, sigma)
        hallway = chosen == HALLWAY
        result: FloatArray = np.where(hallway, math.nan, self._grid[np.where(hallway, 0, chosen)])
        return result

    def value(self, index: int, mu: ArrayLike, sigma: ArrayLike) -> FloatArray:
        """Optimal expected cost from an unknown state after observing at grid ``index``.

        Computed by one look-ahead over the tables (not by interpolating V itself), so it is
        the cost :meth:`next_index` minimises: the cheapest next look, or the hallway from
        ``grid[index]`` when the world allows it and that is cheaper.
        """
        best: FloatArray = self._next_costs(index, mu, sigma)[1].min(axis=-1)
        if self.world.detour_now:
            best = np.minimum(best, self.hallway_cost(float(self._grid[index])))
        return best


def solve_optimal(
    world: World,
    *,
    belief: Belief | None = None,
    resolution: Resolution | None = None,
    reobserve: bool = True,
    settings: PlannerSettings | None = None,
    max_work: float = MAX_SOLVE_WORK,
) -> OptimalPolicy:
    """Solve the dynamic programme for ``world`` from ``belief`` (default the prior).

    Its time is linear in its work, n_grid^2 x n_precision x n_u x n_quad
    (:func:`~.limits.solve_work`): a solve above ``max_work`` is refused before any of it is
    done, with a ValueError naming ``settings.n_grid`` and the resolution's fields (the
    default bound, :data:`~.limits.MAX_SOLVE_WORK`, is about 10 s; ``math.inf`` lifts it).

    ``reobserve=False`` forbids looking again where the robot stands after an observation
    (the reference before that was allowed; its cost is an upper bound of the optimum).
    ``settings`` gives the candidate grid (default :class:`PlannerSettings`'s), the same the
    planner whose plans are measured against the reference uses.
    """
    res = resolution or Resolution()
    check_work((settings or PlannerSettings()).n_grid, res, max_work)
    return OptimalPolicy(
        world,
        world.prior if belief is None else belief,
        res,
        reobserve=reobserve,
        settings=settings,
    )
