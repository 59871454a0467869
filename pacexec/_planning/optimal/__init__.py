"""The optimal reference: the expected cost of the optimal plan with zero planning time.

docs/model.md section 6 asks for "the expected cost of the optimal plan with zero planning time
(dynamic programming over position x belief), which no scheduler can beat". This package
computes it for the continuous Gaussian belief (no K-bin discretisation), on the planner's
candidate grid (:class:`~pacexec.PlannerSettings`), so the K-bin planner's exhausted plans can
be measured against it.

The decision problem
--------------------
The robot stands at ``position`` with belief N(mu, sigma^2). It picks a grid point x_j at or
ahead of it, travels there and observes ((x_j - position) / v_max + t_obs). The classification
is then passable (cost pass(x_j)), impassable (cost detour(x_j)) or unknown; on unknown the robot
is at x_j with the posterior and picks again, at x_j itself or ahead (see below). Observing at
x* is exact, so x* never leaves the state unknown; choosing x* is the feasible plan F. Costs are
those of :mod:`pacexec._model.world`: the robot acts on its classification and pays that
classification's outcome. A root belief that is already classified (|u| > k) is still observed
first, as every plan of the model does -- unless the world lets it take the hallway (below).

Taking the hallway without looking
----------------------------------
docs/model.md section 10: with ``world.detour_now`` (the default) the robot may, at the root and
after every unknown outcome, take the hallway from where it stands at the exact cost
detour(x) = (x - x0 + l_detour) / v_max, no look. The DP weighs it at every decision: the root
from any position, and every unknown state V_j(P, u) (a constant option detour(x_j) of the
state, so it enters the look in place's fixed point as part of its upper bound "ahead"), so
V = min(hallway, looks). The policy names it :data:`HALLWAY` (-1) in its index results and
NaN in :meth:`OptimalPolicy.next_observation`; the simulated missions pay detour(x) from where
they stand and end. With ``detour_now`` false (the paper's forced look, every plan observes
first) no hallway option is computed at all and every number is the reference's as before
(bit for bit). The root value with the action is at most min(detour(x0), the forced-look
value), and equals min(detour(x0), the cheapest first look with the action after it).

Decision on re-observing
------------------------
After an unknown outcome at x_i the next observation may be at any x_j with j >= i: looking
again where the robot stands is allowed. A real mission can do that: the executive starts a new
planning episode after "unknown", and the planner's root candidates are "the first observation
points on the grid at or ahead of the robot" (docs/model.md, section 2), so the mission may observe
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
rho^2 = P'/P. (This is :func:`~pacexec._model.world.outcomes` and
:func:`~pacexec._model.world.posterior` written in u; the code calls those functions.) The
continuation value of an unknown state is therefore a function V_j(P, u) of the grid index j
of the last observation, the precision and u in the fixed band [-k, k] -- a grid in mu could
not resolve the band once sigma is small.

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
next_index`) is the DP's policy, looks in place included, and
:func:`~pacexec._planning.optimal.simulation.simulate_missions` runs it as seeded Monte Carlo
missions with sampled widths and measurements.

Resolution and accuracy
-----------------------
Work is O(n_grid^2 * n_precision * n_u * n_quad) plus the looks in place (small);
:func:`optimal_plan` and :func:`solve_optimal` refuse a solve above ``max_work`` (default
:data:`MAX_SOLVE_WORK`, about 10 s) before starting it, naming the fields that set it. The default
:class:`Resolution` (n_u=97, n_precision=8, n_quad=24, max_looks=4) solves the default 21-point
world in 0.2-0.35 s. For p_passable in {0.1, 0.25, 0.4, 0.8} it agrees with a solve at 4x every
grid and reach to within 2.2e-5 relative (the target is 1e-3); the error is second order in the
u spacing and in 1/n_quad, and the precision grid and reach contribute about 1e-5. One million
seeded Monte Carlo missions of the policy per world agree with the DP value within their 99 %
confidence intervals (half-width 0.05-0.14 % plain; with the true passability as a control
variate, 0.01-0.03 %; |z| <= 2.0), and exact recursion agrees to 1e-4 on 3-point grids with
looks in place and on 4- and 5-point grids strictly ahead (``benchmarks/optimal_convergence.py``,
``tests/planning/test_optimal.py``). :attr:`OptimalResult.error_estimate` is the relative change
from a solve at half the resolution (``max_looks`` halved too), a conservative error estimate (about
1e-5-3e-4 for the default worlds). Worlds with cheap looks (small t_obs against the travel) may
want many looks in place; there a binding cap shows in ``error_estimate``, and a larger
``max_looks`` (with a larger ``n_precision``) is needed.

Modules
-------
- :mod:`.resolution` - :class:`Resolution`, the grid sizes;
- :mod:`.limits` - the work of a solve and its bound (:data:`MAX_SOLVE_WORK`, checked by
  :func:`optimal_plan` and :func:`solve_optimal` before they start), the widest root belief;
- :mod:`.precision` - the posterior precisions of each grid index (the tables' rows);
- :mod:`.policy` - :class:`OptimalPolicy` (the tables and the policy) and :func:`solve_optimal`;
- :mod:`.reference` - :func:`optimal_plan` and its :class:`OptimalResult`;
- :mod:`.simulation` - Monte Carlo missions of a policy (``simulate_missions``), the check.
"""

from __future__ import annotations

from .limits import MAX_SOLVE_WORK as MAX_SOLVE_WORK
from .limits import check_solvable as check_solvable
from .limits import check_work as check_work
from .limits import solve_work as solve_work
from .policy import HALLWAY as HALLWAY
from .policy import OptimalPolicy as OptimalPolicy
from .policy import solve_optimal as solve_optimal
from .reference import OptimalResult as OptimalResult
from .reference import optimal_plan as optimal_plan
from .resolution import Resolution as Resolution

__all__ = [
    "HALLWAY",
    "MAX_SOLVE_WORK",
    "OptimalPolicy",
    "OptimalResult",
    "Resolution",
    "check_solvable",
    "check_work",
    "optimal_plan",
    "solve_optimal",
    "solve_work",
]
