"""Planning while acting: prepare the episode after an "unknown" outcome (docs/model.md, section 7).

After the commitment the robot drives to FP*'s first observation point and observes; if the
observation is "unknown" with reading z, a new episode starts there with z's posterior. While
the robot is busy, a :class:`Preparation` works on that next episode:

- FP*'s own plan tree holds the unknown outcome's K bins (equal widths of its z-interval);
  their states are the posteriors at the bins' conditional means of z. If the outcome was
  expanded, each bin already carries its chosen next observation point: that is taken, free
  (it was charged when it was expanded). Otherwise the bin's likely incumbent is found by
  the coarse pass (:func:`~pacexec._planning.hiding.coarse.coarse_incumbent`) on the bin state,
  charged like any coarse pass; the most probable bins come first.
- When the observation returns "unknown" with reading z, :meth:`Preparation.hint` gives the
  prepared likely incumbent of the bin holding z (None if that bin was not reached in time),
  and the next episode starts with it as its ``hint``: it is evaluated first, and the coarse
  pass is skipped.

Exactness: what is reused is an *order* (which candidate to evaluate first), never a value.
The next episode still evaluates every candidate for z's true posterior, so its finished
cycle 0, and every later cycle, is exactly what an unprepared episode computes. A decision can
differ only through timing: a mid-cycle decision (moving on, or committing on a bracketed FP*
before cycle 0 has finished) is taken at another slice when the order differs, and a commit
taken earlier than cycle 0's end may choose another FP* than the finished cycle would.
``tests/planning/test_prepare.py`` pins this.

Time: every evaluation is charged through :func:`pacexec._clock.compute` (on the wall clock it
runs in the worker thread while the robot moves); the executive counts the preparation's
interval as planning time, and as idle time only where the robot is neither moving nor
observing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Generic

import numpy as np
from scipy.special import ndtr

from ..._model.belief import Belief
from ..._model.space import Point
from ..plans.forest import Plan, PlanHallway
from ..timing import Schedule, charge
from .coarse import coarse_evaluations, coarse_incumbent

if TYPE_CHECKING:
    from ..planner import AnytimePlanner

__all__ = ["Preparation", "PreparedBin"]

_INV_SQRT_2PI = 1.0 / math.sqrt(2.0 * math.pi)


@dataclass(frozen=True, slots=True)
class PreparedBin(Generic[Point]):
    """One bin of FP*'s unknown outcome: its z-range, state and likely next incumbent."""

    z_lo: float
    z_hi: float
    probability: float
    """Probability of the bin given the unknown outcome."""
    belief: Belief
    """The bin's state (posterior at its conditional mean of z)."""
    guess: Point | None
    """Likely first observation point of the next episode's FP* (None: not prepared yet)."""


@dataclass(slots=True)
class Preparation(Generic[Point]):
    """Work for the episode that follows an "unknown" outcome at ``x`` (module docstring)."""

    planner: AnytimePlanner[Point]
    """The planner whose settings and world the preparation uses (a sliced one)."""
    x: Point
    """Where FP* observes first."""
    bins: list[PreparedBin[Point]]
    """The bins in ascending z; ``guess`` filled in as the preparation runs."""
    evaluations: int = 0
    """Evaluations charged so far."""
    charged: float = 0.0
    """Seconds charged so far."""
    order: list[int] = field(default_factory=list)
    """Bins in the order they are prepared (most probable first)."""

    @classmethod
    def of(cls, planner: AnytimePlanner[Point], plan: Plan[Point]) -> Preparation[Point] | None:
        """The preparation for FP*'s plan ``plan``; None when FP* observes at x* (exact) or
        takes the hallway (no outcome is left unknown)."""
        root = plan.root
        if isinstance(root, PlanHallway):
            return None
        unknown = root.unknown
        if unknown is None or not unknown.z_hi > unknown.z_lo:
            return None
        world = planner.world
        k = planner.settings.n_bins
        edges = np.linspace(unknown.z_lo, unknown.z_hi, k + 1)
        bins: list[PreparedBin[Point]] = []
        if unknown.bins is not None:
            for j, b in enumerate(unknown.bins):
                bins.append(
                    PreparedBin(float(edges[j]), float(edges[j + 1]), b.probability, b.belief,
                                b.next.x)
                )  # fmt: skip
        else:
            mu, sig = root.belief.mu, root.belief.sigma
            s = world.noise(root.x)
            pred = math.sqrt(sig * sig + s * s)
            s1 = sig * s / pred
            u = (edges - mu) / pred
            cdf = ndtr(u)
            pdf = np.exp(-0.5 * u * u) * _INV_SQRT_2PI
            mass = np.maximum(cdf[1:] - cdf[:-1], 0.0)
            total = float(mass.sum())
            for j in range(k):
                if mass[j] > 1e-300:
                    z_bar = mu + pred * (pdf[j] - pdf[j + 1]) / mass[j]
                else:
                    z_bar = 0.5 * (edges[j] + edges[j + 1])
                z_bar = min(max(float(z_bar), float(edges[j])), float(edges[j + 1]))
                mu1 = s1 * s1 * (mu / (sig * sig) + z_bar / (s * s))
                prob = float(mass[j]) / total if total > 0 else 1.0 / k
                bins.append(
                    PreparedBin(float(edges[j]), float(edges[j + 1]), prob, Belief(mu1, s1), None)
                )
        return cls(planner, root.x, bins)

    async def run(self) -> None:
        """Prepare the bins, most probable first, charging the clock for each coarse pass."""
        planner = self.planner
        world, space, settings = planner.world, planner.space, planner.settings
        noisy = planner.space.first_looks(self.x).size - 1
        order = sorted(range(len(self.bins)), key=lambda j: (-self.bins[j].probability, j))
        schedule = Schedule()
        for j in order:
            b = self.bins[j]
            if b.guess is None:
                evaluations = coarse_evaluations(settings, noisy)
                cost = settings.tau * evaluations

                def work(belief: Belief = b.belief) -> Point:
                    return space.point(coarse_incumbent(world, space, self.x, belief))

                guess, cost = await charge(settings, work, cost, schedule)
                self.bins[j] = PreparedBin(b.z_lo, b.z_hi, b.probability, b.belief, guess)
                self.evaluations += evaluations
                self.charged += cost
            self.order.append(j)

    def hint(self, x: Point, z: float) -> Point | None:
        """The prepared likely incumbent for reading ``z`` observed at ``x`` (None if none)."""
        if not self.planner.world.same_point(x, self.x) or not self.bins:
            return None
        for b in self.bins:
            if z <= b.z_hi:
                return b.guess
        return self.bins[-1].guess
