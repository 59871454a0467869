"""The public plan tree (a plain, immutable AND/OR tree) and its export from a forest's rows.

Split out of :mod:`pacexec._planning.plans.forest`: what a caller sees of a plan -
:class:`PlanObservation` (OR: observe at x), :class:`PlanUnknown` (AND: the unknown outcome's
bins), :class:`PlanBin` and :class:`Plan` - and how a forest's flat rows become one.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Generic

from scipy.special import ndtr

from ..._model.space import Point
from ..._model.world import Belief
from .kernel import Tables
from .rows import AltRows, NodeRows, StateRows

__all__ = ["Plan", "PlanBin", "PlanHallway", "PlanObservation", "PlanUnknown", "export_plan"]


@dataclass(frozen=True, slots=True)
class PlanObservation(Generic[Point]):
    """An OR node: observe at ``x`` holding ``belief`` (the belief before this observation)."""

    x: Point
    """Observation point (a line coordinate [m] on the corridor)."""
    belief: Belief
    """Belief about the gate width just before observing."""
    unknown: PlanUnknown[Point] | None
    """The unknown outcome; None when it is impossible (``x`` = x*, an exact measurement)."""


@dataclass(frozen=True, slots=True)
class PlanHallway(Generic[Point]):
    """A leaf: take the hallway from ``x`` without looking (docs/model.md, section 10)."""

    x: Point
    """Where the robot stands when it turns to the hallway [m]."""
    belief: Belief
    """Belief about the gate width when it does (no look changes it)."""


@dataclass(frozen=True, slots=True)
class PlanUnknown(Generic[Point]):
    """The unknown outcome of an observation: open (the feasible plan) or expanded into bins."""

    z_lo: float
    """Lower end of the measurements that leave the state unknown [m]."""
    z_hi: float
    """Upper end [m]; the bins split [z_lo, z_hi] into equal widths."""
    reach: float
    """Probability of reaching this outcome from the root."""
    bins: tuple[PlanBin[Point], ...] | None
    """The K bins in ascending z, or None for an open node (go to x*, observe exactly, act)."""


@dataclass(frozen=True, slots=True)
class PlanBin(Generic[Point]):
    """One bin of an expanded unknown outcome, and the observation chosen for its state."""

    probability: float
    """Probability of the bin given the unknown outcome."""
    belief: Belief
    """Posterior at the bin's conditional mean of z."""
    next: PlanObservation[Point] | PlanHallway[Point]
    """The best next step from this state: an observation (at x* it is the feasible plan), or
    the hallway from where the state stands."""


@dataclass(frozen=True, slots=True)
class Plan(Generic[Point]):
    """A fully specified plan from ``origin``: its open nodes follow the feasible plan."""

    origin: Point
    """Robot position from which ``cost`` counts."""
    cost: float
    """Expected time [s] of the plan (C_temp: F at every open node)."""
    root: PlanObservation[Point] | PlanHallway[Point]
    """The first step from the episode's belief: an observation, or the hallway at once."""


def export_plan(
    t: Tables,
    nodes: NodeRows,
    states: StateRows,
    alts: AltRows,
    *,
    k: float,
    candidate: int,
    xi: int,
    origin: Point,
    point: Callable[[int], Point],
    belief: Belief,
    cost: float,
) -> Plan[Point]:
    """The plan tree of ``candidate`` (first observation at candidate ``xi`` from ``belief``,
    C_temp ``cost``): every bin state follows its chosen next point; open nodes follow the
    feasible plan. ``k`` is the world's classification factor; ``point`` gives a candidate's
    point (the world's :meth:`~pacexec._model.candidates.CandidateSpace.point`)."""
    exact = point(t.n - 1)

    def observation(xi: int, node: int, mu: float, sigma: float) -> PlanObservation[Point]:
        belief = Belief(mu, sigma)
        if xi == t.n - 1:
            return PlanObservation(exact, belief, None)
        s_post = float(nodes.s_post[node])
        pred = math.sqrt(sigma * sigma + float(t.noise[xi]) ** 2)
        r = float(nodes.r[node])
        d = float(nodes.d[node])
        z_lo = mu + pred * r * (-k - d)
        z_hi = mu + pred * r * (k - d)
        bins: tuple[PlanBin[Point], ...] | None = None
        s0 = int(nodes.state0[node])
        if s0 >= 0:
            out = []
            for j in range(t.k_bins):
                s = s0 + j
                mu_j = t.width + s_post * float(states.y[s])
                alt = int(states.choice[s])
                nxt: PlanObservation[Point] | PlanHallway[Point]
                if alt < 0:
                    f_look = float(t.feasible_at(xi, ndtr(states.y[s])))
                    if t.takes_hallway(xi, f_look):
                        nxt = PlanHallway(point(xi), Belief(mu_j, s_post))
                    else:
                        nxt = observation(t.n - 1, -1, mu_j, s_post)
                else:
                    nxt = observation(int(alts.action[alt]), int(alts.child[alt]), mu_j, s_post)
                out.append(PlanBin(float(states.weight[s]), Belief(mu_j, s_post), nxt))
            bins = tuple(out)
        return PlanObservation(
            point(xi), belief, PlanUnknown(z_lo, z_hi, float(nodes.reach[node]), bins)
        )

    root_id = candidate if xi < t.n - 1 else -1
    root = observation(xi, root_id, belief.mu, belief.sigma)
    return Plan(origin=origin, cost=cost, root=root)
