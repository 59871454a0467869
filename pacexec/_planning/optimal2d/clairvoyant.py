"""The clairvoyant lower bound of a map of several gates: the true widths known at no cost.

For independent Gaussian priors gate j is passable with probability p_j = Phi((mu_j - W) /
sigma_j); knowing which gates are passable, the robot takes the best route through those
(:meth:`~pacexec._model.map2d.Map2D.route_cost`). The bound is the expectation of that route
over the 2^g passability patterns, enumerated exactly. No plan that has to look can beat it;
the exact optimum of several gates is not computed (section 8 asks for this bound and the
planner exhausted instead).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike
from scipy.special import ndtr

from ..._model.map2d import Map2D
from ..._model.world import Belief

__all__ = ["MAX_ENUMERATED_GATES", "clairvoyant_bound"]

MAX_ENUMERATED_GATES = 3
"""The most gates :func:`clairvoyant_bound` enumerates (2^g passability patterns each; the
feasible plans of section 8 stop at three gates too)."""


def clairvoyant_bound(
    world: Map2D,
    *,
    position: ArrayLike | None = None,
    beliefs: Sequence[Belief] | None = None,
) -> float:
    """E over the priors of the best route given the true widths [s], from ``position``.

    ``beliefs`` gives one belief per gate (default the gates' priors). Exact enumeration of
    which gates are passable, each pattern weighted by its probability under independent
    Gaussian beliefs. ValueError beyond :data:`MAX_ENUMERATED_GATES` gates.
    """
    gates = world.gates
    if len(gates) > MAX_ENUMERATED_GATES:
        raise ValueError(
            f"the clairvoyant bound enumerates at most {MAX_ENUMERATED_GATES} gates; "
            f"this map has {len(gates)}"
        )
    if beliefs is None:
        beliefs = [Belief(*world.prior(g.index)) for g in gates]
    if len(beliefs) != len(gates):
        raise ValueError(f"expected one belief per gate ({len(gates)}); got {len(beliefs)}")
    width = world.spec.robot_width
    p = [float(ndtr((b.mu - width) / b.sigma)) for b in beliefs]
    origin = np.asarray(world.start if position is None else position, dtype=np.float64)
    total = 0.0
    for pattern in itertools.product((False, True), repeat=len(gates)):
        weight = 1.0
        for passable, p_j in zip(pattern, p, strict=True):
            weight *= p_j if passable else 1.0 - p_j
        if weight == 0.0:
            continue
        open_gates = [g.index for g, passable in zip(gates, pattern, strict=True) if passable]
        total += weight * float(world.route_cost(origin, open_gates)[0])
    return total
