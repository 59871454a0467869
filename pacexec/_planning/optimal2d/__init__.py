"""The 2-D optimal reference (zero planning time) on a :class:`~pacexec._model.map2d.Map2D`.

Section 8 of the model page: for one gate, the exact optimum by dynamic programming over
(candidate point, posterior precision, u); for several gates, the clairvoyant lower bound. The
exact optimum of several gates is **not** computed here (nor anywhere in pacexec): the bound
and the planner run to exhaustion stand in for it.

The decision problem (one gate)
-------------------------------
The robot stands at a point with belief N(mu, sigma^2) of the gate's width. It may look at any
candidate observation of the gate (travel d(q, l) / v_max, then t_obs; looks in place allowed:
a fresh measurement with the same noise), the entry and the points within d_exact being exact;
or, with ``detour_now`` (section 9, the default), take the hallway from where it stands,
detour(q), without looking. A look classifies as section 1: passable (u' > k: pass from the
look point), impassable (u' < -k: the hallway from there), or unknown: the robot is at the look
point with the posterior and chooses again. Costs are the model's, as in the 1-D reference:
the robot pays its classification's outcome. (Section 8's robot that reaches the entry
believing "passable" while the gate is too narrow and takes the hallway from there is what a
simulated mission pays; :func:`simulate_missions2d` with ``true_outcomes`` measures it.)

The method
----------
Precision P = 1/sigma^2 grows by 1/s_l^2 with every look whatever it measures, and in
u = (mu - W)/sigma a look from (P, u) gives u' ~ N(rho u, rho^2 - 1), rho^2 = P'/P (the 1-D
reference's change of variable). The continuation of an unknown outcome at look point m is a
table V(P, m, u), u in the band [-k, k]. The cost of a look splits as
d(q, l)/v_max + G(l, P, u): only the travel depends on where the robot stands, so one row of
tables is V(q, u) = min(hallway(q), min_l [travel(q, l) + G(l, P, u)]), a min-plus product
of the travel matrix with G.

- **Precision.** One log-even grid (``n_precision`` nodes) serves every look point: from
  P_b + the least informative look's 1/s^2 to P_b + ``max_looks`` times the most informative
  noisy one's (a look that would pass the top is not offered). Rows are solved from the top
  down, since a look only raises precision. A look whose new precision lands inside the row's
  own cell reads the row itself (linear interpolation in log P): the row is then the fixed
  point of a monotone contraction. Each sweep takes the looks elsewhere from the current row
  and solves every point's look in place exactly (policy iteration on that point's n_u
  equations); the sweeps stop when the row repeats to 1e-13.
- **u.** ``n_u`` nodes on [-k, k], linear interpolation; **the predictive integral** over the
  unknown u' by an ``n_quad``-point Gauss-Legendre rule in probability space, as in 1-D.
- **The root** is solved exactly at its own belief and position (it need be no node).

The size of a solve is n_precision x n_u x looks x (looks + n_quad); :func:`check_solvable`
refuses one beyond :data:`MAX_SOLVE_WORK` with a message naming those fields, before anything
runs.

Accuracy and time (``benchmarks/optimal2d.py``, ``tests/planning/test_optimal2d.py``)
-----------------------------------------------------------------------------------
- ``scenarios/maps/corridor2d.yaml`` (the 1-D corridor drawn in 2-D) reproduces the 1-D
  :func:`~pacexec.optimal_plan` at p 0.1, 0.25, 0.4, 0.8, with and without ``detour_now``, with
  the same first action, to within 3.1e-6 relative at :data:`DEFAULT_RESOLUTION` (7e-6 with
  41 precision nodes): closer than the 1-D reference is to itself at twice its resolution
  (1e-5-2e-5). Both are discretised; the 2-D side's error is mostly its u grid (n_u = 49
  leaves it up to 9e-5 low).
- Seeded Monte Carlo missions of the policy agree with the DP's value within their 95 %
  confidence intervals (office, 1 m lattice, p 0.6: four runs of 200 000 missions at
  -2.7e-4 .. +6.1e-4 relative, half-width 5.4e-4).
- Office at the default lattice (0.5 m, 132 looks) takes 4-6 s with ``detour_now`` and
  15-25 s without (more rows read themselves without the hallway's cap) on one loaded core of
  the project's machine; corner (70 looks) about a third of that.

Modules
-------
- :mod:`.problem` - :class:`GateProblem`, the looks and costs read once from the map;
- :mod:`.tables` - :class:`~.tables.LookTables`, the grids, the tables and a look's expected
  cost from any state;
- :mod:`.policy` - :class:`OptimalPolicy2D` (the solve, the policy), :data:`DEFAULT_RESOLUTION`,
  :func:`check_solvable`;
- :mod:`.reference` - :func:`optimal_plan2d` and its :class:`OptimalResult2D`;
- :mod:`.simulation` - :func:`simulate_missions2d`, :func:`estimate_cost` (Monte Carlo, CI);
- :mod:`.clairvoyant` - :func:`clairvoyant_bound` for several gates.
"""

from __future__ import annotations

from .clairvoyant import MAX_ENUMERATED_GATES as MAX_ENUMERATED_GATES
from .clairvoyant import clairvoyant_bound as clairvoyant_bound
from .policy import DEFAULT_RESOLUTION as DEFAULT_RESOLUTION
from .policy import HALLWAY as HALLWAY
from .policy import MAX_SOLVE_WORK as MAX_SOLVE_WORK
from .policy import OptimalPolicy2D as OptimalPolicy2D
from .policy import check_solvable as check_solvable
from .policy import solve_work as solve_work
from .problem import GateProblem as GateProblem
from .reference import OptimalResult2D as OptimalResult2D
from .reference import optimal_plan2d as optimal_plan2d
from .reference import root_belief as root_belief
from .simulation import MonteCarlo2D as MonteCarlo2D
from .simulation import PolicyMissions2D as PolicyMissions2D
from .simulation import estimate_cost as estimate_cost
from .simulation import simulate_missions2d as simulate_missions2d

__all__ = [
    "DEFAULT_RESOLUTION",
    "HALLWAY",
    "MAX_ENUMERATED_GATES",
    "MAX_SOLVE_WORK",
    "GateProblem",
    "MonteCarlo2D",
    "OptimalPolicy2D",
    "OptimalResult2D",
    "PolicyMissions2D",
    "check_solvable",
    "clairvoyant_bound",
    "estimate_cost",
    "optimal_plan2d",
    "root_belief",
    "simulate_missions2d",
    "solve_work",
]
