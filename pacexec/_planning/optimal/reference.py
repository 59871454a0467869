"""The optimal reference as a result: the cost, the first look and the bounds around them."""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from ..._model.world import Belief, World, detour_cost, feasible_cost, pass_cost, prob_passable
from ..settings import PlannerSettings
from .limits import MAX_SOLVE_WORK, check_work
from .policy import HALLWAY, OptimalPolicy
from .resolution import Resolution

__all__ = ["OptimalResult", "optimal_plan"]


@dataclass(frozen=True, slots=True, kw_only=True)
class OptimalResult:
    """The optimal plan's expected cost from one robot position and belief.

    Every cost follows the world's ``detour_now`` switch (docs/model.md section 10): with it
    (the default) the optimum may take the hallway at once or after any unknown outcome;
    without it every plan observes first (the paper's forced look). ``hallway_cost``,
    ``looking_cost`` and ``forced_look_cost`` say where looking pays.
    """

    optimal_cost: float
    """Expected time [s] of the optimal plan with zero planning time, under the world's
    ``detour_now``: min(``hallway_cost``, ``looking_cost``) with it, ``looking_cost`` without."""
    first_observation: float
    """The first observation point [m] of the best plan that looks first, on the candidate
    grid: the optimal plan's first look, unless ``hallway_first`` (then the optimal plan
    takes the hallway at once and this is the look it prefers to all others)."""
    first_index: int
    """Its index in the candidate grid (never :data:`~.policy.HALLWAY`; see ``hallway_first``)."""
    hallway_first: bool
    """Whether the optimal first action is the hallway at once, without looking (only with
    ``detour_now``; strictly cheaper than every first look)."""
    detour_now: bool
    """The world's switch the costs follow: the hallway without looking allowed or not."""
    hallway_cost: float
    """detour(position): taking the hallway at once, without looking [s] (reported whatever
    the switch, for comparison)."""
    looking_cost: float
    """The least of ``candidate_costs``: the best plan that looks first [s] (the hallway
    still allowed after an unknown outcome with ``detour_now``)."""
    forced_look_cost: float | None
    """The optimum with ``detour_now`` false [s]: every plan observes first and never takes
    the hallway without a decisive look (the paper's reference; ``optimal_cost`` itself when
    the world has the switch off). forced_look_cost / optimal_cost is what the hallway
    action saves. None when not computed (``optimal_plan(..., forced_look=False)``)."""
    position: float
    """Robot position [m] from which the costs count."""
    belief: Belief
    """The robot's belief at the root."""
    candidates: tuple[float, ...]
    """The root's candidate first observation points: grid points at or ahead of the robot."""
    candidate_costs: tuple[float, ...]
    """Expected cost [s] of observing first at each candidate, then acting optimally (the
    hallway among the later options with ``detour_now``)."""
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
        """A JSON-ready dictionary of every field; ``first_point`` repeats
        ``first_observation`` under the key a map's optimum uses too
        (:meth:`~pacexec.OptimalResult2D.to_dict`), so one reader serves both worlds."""
        return {
            "optimal_cost": self.optimal_cost,
            "first_observation": self.first_observation,
            "first_point": self.first_observation,
            "first_index": self.first_index,
            "hallway_first": self.hallway_first,
            "detour_now": self.detour_now,
            "hallway_cost": self.hallway_cost,
            "looking_cost": self.looking_cost,
            "forced_look_cost": self.forced_look_cost,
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
    forced_look: bool = True,
    reobserve: bool = True,
    settings: PlannerSettings | None = None,
    max_work: float = MAX_SOLVE_WORK,
) -> OptimalResult:
    """The optimal plan with zero planning time, from ``position`` (default x0) and ``belief``.

    ``belief`` defaults to the prior; ``settings`` gives the candidate grid (default
    :class:`~pacexec.PlannerSettings`'s). The optimum follows ``world.detour_now``; with it on
    and ``forced_look``, the programme is solved a second time with it off to fill
    ``forced_look_cost`` (double the work; None without ``forced_look``). With
    ``estimate_error`` the programme is solved again at half the resolution (about 1/8 of the
    work) to fill ``coarse_cost`` and ``error_estimate``.

    The time is bounded by the sizes: a solve whose work n_grid^2 x n_precision x n_u x n_quad
    exceeds ``max_work`` (default :data:`~.limits.MAX_SOLVE_WORK`, about 10 s a solve) is
    refused before any of it is done, with a ValueError naming ``settings.n_grid`` and the
    resolution's fields; ``max_work=math.inf`` lifts the bound (a convergence study). A root
    belief narrower than 1e-9 m is solved at that width with its own u, so its cost is finite;
    one wider than 1e100 m is refused (a ValueError, not an overflow).
    """
    root = world.prior if belief is None else belief
    origin = world.x0 if position is None else float(position)
    res = resolution or Resolution()
    check_work((settings or PlannerSettings()).n_grid, res, max_work)
    policy = OptimalPolicy(world, root, res, reobserve=reobserve, settings=settings)
    first, costs = policy.root_costs(origin)
    best = int(np.argmin(costs))
    looking = float(costs[best])
    hallway = float(detour_cost(world, origin))
    cost = policy.root_value(origin)
    forced: float | None = looking if not world.detour_now else None
    if world.detour_now and forced_look:
        forced_world = world.model_copy(update={"detour_now": False})
        forced_policy = OptimalPolicy(
            forced_world, root, res, reobserve=reobserve, settings=settings
        )
        forced = forced_policy.root_value(origin)
    coarse: float | None = None
    error: float | None = None
    if estimate_error:
        half = OptimalPolicy(world, root, res.scaled(0.5), reobserve=reobserve, settings=settings)
        coarse = half.root_value(origin)
        error = abs(cost - coarse) / cost
    p = float(prob_passable(world, root.mu, root.sigma))
    informed = p * float(pass_cost(world, origin)) + (1.0 - p) * float(detour_cost(world, origin))
    grid = policy.grid
    return OptimalResult(
        optimal_cost=cost,
        first_observation=float(grid[first + best]),
        first_index=first + best,
        hallway_first=policy.first_index(origin) == HALLWAY,
        detour_now=world.detour_now,
        hallway_cost=hallway,
        looking_cost=looking,
        forced_look_cost=forced,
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
