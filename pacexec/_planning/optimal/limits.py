"""What the dynamic programme can solve in bounded time: its work, and the widest root belief.

A solve's time is linear in its work, n_grid^2 x n_precision x n_u x n_quad; :func:`check_work`
refuses one above a bound before any of it is done, with a message naming the fields that set
it. :func:`~pacexec._planning.optimal.optimal_plan` and
:func:`~pacexec._planning.optimal.solve_optimal` check :data:`MAX_SOLVE_WORK` by default (a
convergence study passes ``max_work=math.inf``); the commands check it before they start.
"""

from __future__ import annotations

import math

from ..._model.world import Belief
from .resolution import Resolution

__all__ = [
    "MAX_SOLVE_WORK",
    "SIGMA_CEILING",
    "SIGMA_FLOOR",
    "SIGMA_FLOOR_U",
    "WORK_PER_SECOND",
    "check_solvable",
    "check_width",
    "check_work",
    "solve_work",
]

#: The narrowest root belief solved as given, relative to max(1 m, |W|): below it the means
#: W + u sigma of the tables' nodes are not apart in floating point (a NaN from 1e-15 m). A
#: narrower belief is solved at this width with its own u = (mu - W) / sigma (clipped to
#: +-SIGMA_FLOOR_U, where Phi is 0 or 1 to the last bit), so its p is kept; a look's precision
#: is then at most (1e-9 / s)^2 of the prior's, too little to tell such widths apart, and the
#: cost moves by under 1e-8 relative (1e-8 m: 74.39999988 s, 1e-9 m: 74.40000048 s, limit 74.4).
SIGMA_FLOOR = 1e-9
SIGMA_FLOOR_U = 40.0
#: The widest root belief solved [m]: its precision 1/sigma^2 must stay a normal float.
SIGMA_CEILING = 1e100
#: The most work (n_grid^2 x n_precision x n_u x n_quad) one solve may take: about 10 s here.
MAX_SOLVE_WORK = 2e8
#: Work done per second, about (the default world's 21 points: 0.3 s), for messages.
WORK_PER_SECOND = 2e7


def solve_work(n_grid: int, resolution: Resolution) -> float:
    """The work of one solve: n_grid^2 x n_precision x n_u x n_quad (its time is linear in it)."""
    r = resolution
    return float(n_grid) ** 2 * r.n_precision * r.n_u * r.n_quad


def _too_much(n_grid: int, resolution: Resolution, max_work: float) -> str | None:
    """Why a solve of ``n_grid`` points at ``resolution`` exceeds ``max_work``, or None."""
    work = solve_work(n_grid, resolution)
    if not work > max_work:
        return None
    limit = math.isqrt(int(max_work / solve_work(1, resolution)))
    return (
        f"the optimal reference on {n_grid} grid points takes n_grid^2 x n_precision x n_u "
        f"x n_quad = {work:.3g} steps (about {work / WORK_PER_SECOND:.3g} s); expected at "
        f"most {max_work:.3g} (n_grid <= {limit} at this resolution)"
    )


def check_work(n_grid: int, resolution: Resolution, max_work: float = MAX_SOLVE_WORK) -> None:
    """Raise ValueError, naming the fields, if a solve's work would exceed ``max_work``.

    The API's check (:func:`~pacexec._planning.optimal.optimal_plan`): the message names
    ``settings.n_grid`` and the :class:`Resolution` fields that set the work, the largest
    ``n_grid`` within the bound, and ``max_work`` (``math.inf`` lifts it).
    """
    reason = _too_much(n_grid, resolution, max_work)
    if reason is not None:
        r = resolution
        raise ValueError(
            f"settings.n_grid={n_grid} with Resolution(n_u={r.n_u}, n_precision={r.n_precision}, "
            f"n_quad={r.n_quad}): {reason}; a smaller n_grid or a coarser resolution solves in "
            f"bounded time, and max_work=math.inf lifts the bound"
        )


def check_solvable(n_grid: int, resolution: Resolution, belief: Belief | None = None) -> None:
    """Raise ValueError if a solve would take too long (:data:`MAX_SOLVE_WORK`) or if
    ``belief`` is wider than :data:`SIGMA_CEILING`: the commands' check, before they start
    (their message names the scenario's field, ``planner.n_grid``)."""
    reason = _too_much(n_grid, resolution, MAX_SOLVE_WORK)
    if reason is not None:
        raise ValueError(reason)
    if belief is not None:
        check_width(belief)


def check_width(belief: Belief) -> None:
    """Raise ValueError if ``belief`` is wider than :data:`SIGMA_CEILING` (or not a number)."""
    if not belief.sigma <= SIGMA_CEILING:
        raise ValueError(
            f"the optimal reference needs a belief sigma of at most {SIGMA_CEILING:g} m; "
            f"got {belief.sigma:g}"
        )
