"""The one-gate 2-D optimal reference as a result: the cost, the first action and the bounds."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike
from scipy.special import ndtr, ndtri

from ..._model.map2d import GateRef, Map2D
from ..._model.world import Belief
from ..optimal.resolution import Resolution
from .policy import DEFAULT_RESOLUTION, HALLWAY, OptimalPolicy2D
from .problem import GateProblem

__all__ = ["OptimalResult2D", "optimal_plan2d", "root_belief"]


@dataclass(frozen=True, slots=True, kw_only=True)
class OptimalResult2D:
    """The optimal one-gate plan's expected cost in 2-D from one robot position and belief.

    Like the 1-D :class:`~pacexec.OptimalResult`: every cost follows ``detour_now`` (section
    9); ``hallway_cost``, ``looking_cost`` and ``forced_look_cost`` say where looking pays.
    ``policy`` is the solved programme, to simulate (``simulate_missions2d``) or to query.
    """

    optimal_cost: float
    """Expected time [s] of the optimal plan with zero planning time: min(``hallway_cost``,
    ``looking_cost``) with ``detour_now``, ``looking_cost`` without."""
    hallway_first: bool
    """Whether the optimal first action is the hallway at once (only with ``detour_now``)."""
    first_point: tuple[float, float]
    """The best first look's point [m] (the optimal first action unless ``hallway_first``)."""
    first_gate: str
    """The gate that look is aimed at."""
    first_look: int
    """Its index among the policy's looks (``policy.problem.points``)."""
    first_candidate: int
    """Its index among the map's candidates."""
    detour_now: bool
    """Whether the hallway without looking was allowed (at the root and after unknown)."""
    hallway_cost: float
    """The hallway at once from ``position`` [s] (whatever the switch, for comparison)."""
    looking_cost: float
    """The best plan that looks first [s] (the hallway after unknown with ``detour_now``)."""
    forced_look_cost: float | None
    """The optimum with ``detour_now`` false [s] (None when not computed)."""
    position: tuple[float, float]
    """Where the costs count from [m]."""
    belief: Belief
    """The root belief of the gate's width."""
    feasible_cost: float
    """F at the root: go to the best exact look (the entry, or a point within d_exact), look,
    pass or take the hallway [s] (NaN if the map offers no exact look)."""
    perfect_information_cost: float
    """The width known for free: p min(pass, hallway) + (1 - p) hallway [s] (a lower bound)."""
    resolution: Resolution
    """The grid sizes used."""
    n_looks: int
    """Candidate observations of the gate (the DP's look points)."""
    sweeps: int
    """Value-iteration sweeps the solve took (rows whose own looks read themselves)."""
    coarse_cost: float | None
    """The same cost at half the resolution (None when not computed)."""
    error_estimate: float | None
    """|optimal_cost - coarse_cost| / optimal_cost (None when not computed)."""
    policy: OptimalPolicy2D = field(repr=False, compare=False)
    """The solved programme under ``detour_now``."""

    def to_dict(self) -> dict[str, object]:
        """A JSON-ready dictionary of every field but ``policy``."""
        return {
            "optimal_cost": self.optimal_cost,
            "hallway_first": self.hallway_first,
            "first_point": list(self.first_point),
            "first_gate": self.first_gate,
            "first_look": self.first_look,
            "first_candidate": self.first_candidate,
            "detour_now": self.detour_now,
            "hallway_cost": self.hallway_cost,
            "looking_cost": self.looking_cost,
            "forced_look_cost": self.forced_look_cost,
            "position": list(self.position),
            "belief": {"mu": self.belief.mu, "sigma": self.belief.sigma},
            "feasible_cost": self.feasible_cost,
            "perfect_information_cost": self.perfect_information_cost,
            "resolution": self.resolution.to_dict(),
            "n_looks": self.n_looks,
            "sweeps": self.sweeps,
            "coarse_cost": self.coarse_cost,
            "error_estimate": self.error_estimate,
        }

    def to_json(self, *, indent: int | None = 2) -> str:
        """:meth:`to_dict` as JSON text."""
        return json.dumps(self.to_dict(), indent=indent)


def root_belief(world: Map2D, gate: GateRef = 0, *, p_passable: float | None = None) -> Belief:
    """The gate's prior N(mu0, sigma0^2), or with ``p_passable`` the prior of the same sigma0
    whose P(w > W) is that (mu = W + sigma0 Phi^-1(p), section 1's rule)."""
    mu0, sigma0 = world.prior(gate)
    if p_passable is None:
        return Belief(mu0, sigma0)
    if not 0.0 < p_passable < 1.0:
        raise ValueError(f"p_passable must lie in (0, 1); got {p_passable}")
    return Belief(world.spec.robot_width + sigma0 * float(ndtri(p_passable)), sigma0)


def optimal_plan2d(
    world: Map2D,
    *,
    belief: Belief | None = None,
    p_passable: float | None = None,
    position: ArrayLike | None = None,
    detour_now: bool = True,
    resolution: Resolution | None = None,
    forced_look: bool = True,
    estimate_error: bool = False,
    gate: GateRef = 0,
) -> OptimalResult2D:
    """The optimal one-gate plan with zero planning time on a 2-D map, exactly (section 8).

    From ``position`` (default the map's start) with ``belief`` (default the gate's prior; or
    give ``p_passable`` for the prior with that P(w > W) and the gate's sigma0). With
    ``detour_now`` (the default) the hallway from where the robot stands is an option at the
    root and after every unknown outcome; ``forced_look`` solves a second time without it to
    fill ``forced_look_cost``; ``estimate_error`` solves again at half the resolution.
    ValueError on a map of several gates (:func:`clairvoyant_bound` bounds those) and when the
    programme is too large (:func:`check_solvable`).
    """
    if belief is not None and p_passable is not None:
        raise ValueError("give belief or p_passable, not both")
    problem = GateProblem.from_map(world, gate)
    root = belief if belief is not None else root_belief(world, gate, p_passable=p_passable)
    res = resolution or DEFAULT_RESOLUTION
    origin = np.asarray(world.start if position is None else position, dtype=np.float64)
    policy = OptimalPolicy2D(problem, root, res, detour_now=detour_now)
    costs = policy.root_costs(origin)
    best = int(np.argmin(costs))
    looking = float(costs[best])
    hallway = problem.hallway_from(origin)
    cost = policy.root_value(origin)
    forced: float | None = None if detour_now else looking
    if detour_now and forced_look:
        forced = OptimalPolicy2D(problem, root, res, detour_now=False).root_value(origin)
    coarse: float | None = None
    error: float | None = None
    if estimate_error:
        half = OptimalPolicy2D(problem, root, res.scaled(0.5), detour_now=detour_now)
        coarse = half.root_value(origin)
        error = abs(cost - coarse) / cost
    p = float(ndtr((root.mu - problem.robot_width) / root.sigma))
    through = float(world.pass_cost(origin, problem.gate)[0])
    informed = p * min(through, hallway) + (1.0 - p) * hallway
    exact = np.flatnonzero(problem.noise == 0.0)
    feasible = math.nan
    if exact.size:
        feasible = float(
            np.min(
                problem.travel_from(origin)[exact]
                + problem.t_obs
                + p * problem.pass_cost[exact]
                + (1.0 - p) * problem.detour[exact]
            )
        )
    point = problem.points[best]
    return OptimalResult2D(
        optimal_cost=cost,
        hallway_first=policy.first_action(origin) == HALLWAY,
        first_point=(float(point[0]), float(point[1])),
        first_gate=world.gates[problem.gate].name,
        first_look=best,
        first_candidate=int(problem.candidate[best]),
        detour_now=detour_now,
        hallway_cost=hallway,
        looking_cost=looking,
        forced_look_cost=forced,
        position=(float(origin[0]), float(origin[1])),
        belief=root,
        feasible_cost=feasible,
        perfect_information_cost=informed,
        resolution=res,
        n_looks=problem.n_looks,
        sweeps=policy.sweeps,
        coarse_cost=coarse,
        error_estimate=error,
        policy=policy,
    )
