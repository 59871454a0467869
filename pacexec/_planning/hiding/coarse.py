"""The coarse pass, shared by sliced and prepared episodes.

It belongs to planning while acting (docs/model.md, section 7): :func:`coarse_incumbent` guesses
the likely incumbent of a cycle 0 cheaply (:mod:`.slicing` evaluates it first, :mod:`.prepare`
prepares it for the episode after an "unknown" outcome).
"""

from __future__ import annotations

import math
from typing import TypeVar

import numpy as np
from numpy.typing import NDArray

from ..._model.belief import Belief, look_outcomes, prob_passable
from ..._model.candidates import CandidateSpace, PlanningWorld
from ..._model.space import Point
from ..incumbent import keep_incumbent
from ..settings import PlannerSettings

__all__ = ["coarse_costs", "coarse_evaluations", "coarse_incumbent", "hallway_holds"]

T = TypeVar("T")
FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]


def coarse_costs(
    world: PlanningWorld[Point], space: CandidateSpace[Point], origin: Point, belief: Belief
) -> tuple[IntArray, FloatArray]:
    """(candidates, coarse C_temp) of the candidates an episode from ``origin`` looks at first.

    The unknown outcome of observing at x is priced as one bin: F(x, q) with
    q = clip((p(b) - P(passable at x)) / P(unknown at x), 0, 1) (classifications taken as
    right). x* (last) gets its exact feasible plan. Costs count from ``origin``; the outcome
    probabilities and costs are the model's own (:func:`~pacexec._model.belief.look_outcomes`;
    a look's cost as :func:`~pacexec._model.world.look_cost` and
    :func:`~pacexec._model.world.feasible_cost` price it on the corridor).
    """
    t = space.tables
    first = space.first_looks(origin)
    noisy = first[:-1]
    v_max, t_obs = world.v_max, world.t_obs
    p = float(prob_passable(world, belief.mu, belief.sigma))
    pass_star, detour_star = t.pass_[-1], t.detour[-1]
    f_root = _root_feasible(world, space, origin, p)
    if noisy.size == 0:
        return first, np.array([f_root])
    out = look_outcomes(world.robot_width, world.k, belief.mu, belief.sigma, t.noise[noisy])
    q = np.clip((p - out.p_pass) / np.maximum(out.p_unknown, 1e-300), 0.0, 1.0)
    look = (
        space.distances_from(origin, noisy) / v_max
        + t_obs
        + out.p_pass * t.pass_[noisy]
        + out.p_imp * t.detour[noisy]
    )
    feasible = t.to_exact[noisy] / v_max + t_obs + q * pass_star + (1.0 - q) * detour_star
    return first, np.append(look + out.p_unknown * feasible, f_root)


def coarse_incumbent(
    world: PlanningWorld[Point], space: CandidateSpace[Point], origin: Point, belief: Belief
) -> int:
    """The coarse pass's FP*, a candidate of ``space``: its cheapest noisy candidate if cheaper
    than x*, else x*."""
    first, cost = coarse_costs(world, space, origin, belief)
    return int(first[keep_incumbent(cost, np.ones(first.size, dtype=bool), first.size - 1)])


def hallway_holds(
    world: PlanningWorld[Point], space: CandidateSpace[Point], origin: Point, belief: Belief
) -> bool:
    """Whether the hallway now from ``origin`` is strictly cheaper than x*'s feasible plan.

    Both are known in closed form before anything is evaluated, so this is the root's FP*
    (docs/model.md, section 10): when it holds, the hallway is FP* when cycle 0 starts, and the
    strict criterion lets the robot move nowhere until a look beats it.
    """
    if not world.detour_now:
        return False
    p = float(prob_passable(world, belief.mu, belief.sigma))
    return space.hallway_time(origin) < _root_feasible(world, space, origin, p)


def _root_feasible(
    world: PlanningWorld[Point], space: CandidateSpace[Point], origin: Point, p: float
) -> float:
    """x*'s feasible plan from ``origin``: drive to x*, observe exactly, act on p [s]."""
    t = space.tables
    travel = space.exact_distance_from(origin) / world.v_max
    return float(travel + world.t_obs + p * t.pass_[-1] + (1.0 - p) * t.detour[-1])


def coarse_evaluations(settings: PlannerSettings, candidates: int) -> int:
    """Evaluations charged for a coarse pass over ``candidates`` noisy candidates.

    Two normal CDFs a candidate against about 2K + 2 for one (bin x action) evaluation.
    """
    return math.ceil(2 * candidates / (2 * settings.n_bins + 2)) if candidates > 0 else 0
