"""The 1-D gate world of Miura and Shirai (1998), section 1 of docs/model.md.

Pure numpy/scipy, no asyncio. Everything here is a function of a validated :class:`World` and of
Gaussian beliefs about the gate width ``w``; the functions broadcast over numpy arrays so the
planner can evaluate many bins and observation points at once.

::

    detour (hallway) <---- x0 ------------- x* --[gate at x_gate]---- l_after ----> destination

Units are metres and seconds; every cost is an expected time in seconds.

Choices this module makes where docs/model.md leaves room:

- The prior is given either as ``mu0`` or as ``p_passable`` (mu0 = W + sigma0 * Phi^-1(p)); with
  neither, ``p_passable = 0.4``, the paper's middle case.
- Vision noise ``s(x) = a * (x* - x)^n`` for ``x < x*`` and exactly 0 at and beyond x*.
- Classification boundaries are strict (``mu1 - k*s1 > W`` is passable), so a measurement that
  lands exactly on a boundary is "unknown"; this has probability zero and only matters for
  hand-written tests.
- At ``x*`` (``s = 0``) the posterior is the measurement itself, so the outcome is passable when
  ``z > W`` and impassable otherwise; the unknown outcome has probability 0 and an empty
  z-interval ``[W, W]``.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal, Self

import numpy as np
from numpy.typing import ArrayLike, NDArray
from pydantic import BaseModel, ConfigDict, Field, model_validator
from scipy.special import ndtri

from .belief import (
    Belief,
    Outcomes,
    check_belief,
    look_outcomes,
    posterior,
    prob_passable,
)
from .candidates import TOLERANCE, CandidateTables, IntArray
from .limits import MAX_MAGNITUDE, finite_number

__all__ = [
    "MAX_SECONDS",
    "POSITION_TOLERANCE",
    "Belief",
    "CorridorSpace",
    "Outcomes",
    "World",
    "check_belief",
    "check_on_corridor",
    "check_vision_on_grid",
    "corridor_space",
    "detour_cost",
    "detour_destination",
    "feasible_cost",
    "gate_destination",
    "improvement_upper_bound",
    "look_cost",
    "outcomes",
    "pass_cost",
    "posterior",
    "prob_passable",
    "vision_sigma",
]

FloatArray = NDArray[np.float64]

#: The prior probability of a passable gate when a scenario gives neither mu0 nor p_passable.
DEFAULT_P_PASSABLE = 0.4

MAX_SECONDS = 1e9
"""The longest any one thing of a mission may last [s], about 32 years: a longer drive,
observation, planning cycle, deadline or delay is a mistake in the scenario."""

#: The planner settings that the world held before 0.2 (see PlannerSettings).
MOVED_TO_PLANNER = ("n_grid", "n_bins", "tau")

#: Positions closer than this [m] are the same point: robots arrive exactly, floats do not, and
#: grid points computed by ``linspace`` may miss a position given in a scenario by an ulp.
POSITION_TOLERANCE = TOLERANCE

#: Bounds of the vision noise before x* [m]: finer is "exact" in all but name, coarser is blind.
MIN_VISION_SIGMA = 1e-9
MAX_VISION_SIGMA = 1e6


class World(BaseModel):
    """Parameters of the gate world, with docs/model.md's defaults (metres, seconds).

    Immutable and validated: every number is finite; geometry must satisfy
    ``x0 < x_star <= x_gate``; at most one of ``mu0`` and ``p_passable`` may be given.
    """

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    x0: float = Field(default=0.0, description="start of the robot [m]")
    x_star: float = Field(
        default=10.0, description="zero-uncertainty point, just before the gate [m]"
    )
    x_gate: float = Field(default=10.5, description="position of the gate [m]")
    l_after: float = Field(
        default=5.0, ge=0.0, description="distance from the gate to the destination [m]"
    )
    l_detour: float = Field(
        default=30.0,
        gt=0.0,
        description="distance from x0 through the hallway to the destination [m]",
    )
    v_max: float = Field(default=0.5, gt=0.0, description="top speed of the robot [m/s]")
    t_obs: float = Field(default=2.0, ge=0.0, description="time of one observation [s]")
    robot_width: float = Field(default=0.7, gt=0.0, description="robot width W [m]")
    sigma0: float = Field(
        default=0.2, gt=0.0, description="prior standard deviation of the gate width [m]"
    )
    mu0: float | None = Field(default=None, gt=0.0, description="prior mean of the gate width [m]")
    p_passable: float | None = Field(
        default=None, gt=0.0, lt=1.0, description="prior probability that the gate is passable"
    )
    vision_a: float = Field(
        default=0.01, gt=0.0, description="vision noise coefficient a [m^(1-n)]"
    )
    vision_n: float = Field(default=2.0, ge=0.0, description="vision noise exponent n")
    k: float = Field(default=2.0, gt=0.0, description="confidence multiplier of the classification")
    detour_now: bool = Field(
        default=True,
        strict=True,
        description=(
            "the robot may take the hallway without looking, at the start and after every "
            "unknown outcome (docs/model.md section 10); false keeps the paper's forced look"
        ),
    )

    @model_validator(mode="before")
    @classmethod
    def _refuse_planner_settings(cls, data: Any) -> Any:
        # Before 0.2 the world held the planner's settings; say where they went.
        if isinstance(data, dict):
            for name in MOVED_TO_PLANNER:
                if name in data:
                    raise ValueError(
                        f"{name} is a planner setting now: give it as planner.{name} in a "
                        f"scenario, or PlannerSettings({name}=...) in Python"
                    )
        return data

    @model_validator(mode="after")
    def _check_consistency(self) -> Self:
        if not self.x0 < self.x_star:
            raise ValueError(f"x0 must lie before x_star; got x0={self.x0}, x_star={self.x_star}")
        if not self.x_star <= self.x_gate:
            raise ValueError(
                f"x_star must not lie beyond x_gate; got x_star={self.x_star}, x_gate={self.x_gate}"
            )
        if self.mu0 is not None and self.p_passable is not None:
            raise ValueError("give mu0 or p_passable, not both")
        check_vision_on_grid(self, None)
        return self

    # -- derived quantities ----------------------------------------------------------------

    @property
    def prior_mean(self) -> float:
        """mu0, from the field or from ``p_passable``."""
        if self.mu0 is not None:
            return self.mu0
        p = DEFAULT_P_PASSABLE if self.p_passable is None else self.p_passable
        return float(self.robot_width + self.sigma0 * ndtri(p))

    @property
    def prior(self) -> Belief:
        """The prior belief N(mu0, sigma0^2) about the gate width."""
        return Belief(self.prior_mean, self.sigma0)

    # -- the world interface (:class:`~pacexec._model.space.WorldModel`): points on the line --

    def as_point(self, value: object) -> float | None:
        """A finite line coordinate of at most :data:`~pacexec._model.limits.MAX_MAGNITUDE`."""
        return finite_number(value, MAX_MAGNITUDE)

    def start_point(self) -> float:
        """x0."""
        return self.x0

    def exact_point(self) -> float:
        """x*: a look there measures the width exactly."""
        return self.x_star

    def destination(self, route: Literal["gate", "detour"]) -> float:
        """The line coordinate where ``route`` ends (:func:`gate_destination`,
        :func:`detour_destination`)."""
        return gate_destination(self) if route == "gate" else detour_destination(self)

    def noise(self, point: float) -> float:
        """s(x) of one look from ``point`` (:func:`vision_sigma`)."""
        return float(vision_sigma(self, point))

    def distance(self, a: float, b: float) -> float:
        """|b - a|: the corridor is a line."""
        return abs(b - a)

    def along(self, a: float, b: float, done: float, total: float) -> float:
        """a + (b - a) done / total."""
        return a + (b - a) * done / total

    def same_point(self, a: float, b: float) -> bool:
        """Within :data:`POSITION_TOLERANCE`."""
        return abs(a - b) <= POSITION_TOLERANCE

    def passed(self, position: float, point: float) -> bool:
        """``point`` lies behind ``position`` (beyond the tolerance): not :meth:`ahead`."""
        return not bool(self.ahead(position, point))

    def ahead(self, position: float, points: ArrayLike) -> NDArray[np.bool_]:
        """Which ``points`` lie at or ahead of ``position`` (within :data:`POSITION_TOLERANCE`):
        the corridor's one rule of "not passed", for the planner's arrays and the criteria."""
        return np.asarray(points, dtype=np.float64) >= position - POSITION_TOLERANCE

    def candidate_points(self, count: int) -> NDArray[np.float64]:
        """The planner's candidate observation points: ``count`` evenly spaced on [x0, x*],
        x* included, in ascending order."""
        return np.linspace(self.x0, self.x_star, count)

    def candidate_space(self, count: int) -> CorridorSpace:
        """The planner's candidates: the grid of ``count`` points on [x0, x*]
        (:class:`CorridorSpace`)."""
        return corridor_space(self, count)

    def consistent_target(
        self,
        position: float,
        points: Sequence[float],
        towards: float | None,
        *,
        hallway: bool = False,
        regret: float = 0.0,
    ) -> float:
        """The nearest of ``points`` not behind ``position`` (on the way to all of them,
        wherever ``towards`` is); ``position`` when every one is behind it (only a strategy
        that drove past its points gets there, and it must not move on). The hallway
        (``hallway``) starts back towards x0, away from every point ahead: the robot stands.

        With ``regret`` the robot may pass the nearest point by ``regret / 2`` (its way back to
        it is then ``regret`` longer) on its way ``towards`` (else to the nearest point), and
        no farther; with ``hallway`` the hallway lies behind it, so it may drive
        ``regret / 2`` ahead of where it stands. Points behind the robot are not asked, as
        in the strict rule."""
        ahead = [p for p in points if not self.passed(position, p)]
        if regret <= 0.0:
            if hallway:
                return position
            return max(min(ahead), position) if ahead else position
        if not ahead:
            return position
        nearest = min(ahead)
        aim = nearest if towards is None or self.passed(position, towards) else towards
        reach = (position if hallway else nearest) + 0.5 * regret
        return max(min(aim, reach), position)


def check_vision_on_grid(world: World, n_grid: int | None) -> None:
    """Raise ValueError unless the vision noise is a usable number on an ``n_grid`` grid.

    Only x* measures exactly (docs/model.md); a planner divides by the noise of every other
    grid point, so it must be a number a float can square, at x0 and one grid step before x*
    (``n_grid`` None: at x0 only). The check works in logarithms, so a huge exponent cannot
    overflow while it is checked.
    """
    log_a = math.log10(world.vision_a)
    span = world.x_star - world.x0
    distances = [span] if n_grid is None else [span, span / (n_grid - 1)]
    logs = [log_a + world.vision_n * math.log10(d) for d in distances]
    low, high = math.log10(MIN_VISION_SIGMA), math.log10(MAX_VISION_SIGMA)
    if low <= min(logs) and max(logs) <= high:
        return
    near = "" if n_grid is None else f"10^{logs[-1]:.3g} m one grid step before x_star and "
    raise ValueError(
        f"vision noise s(x) = vision_a * (x_star - x)^vision_n must lie within "
        f"[{MIN_VISION_SIGMA:g}, {MAX_VISION_SIGMA:g}] m on the grid before x_star; "
        f"got {near}10^{logs[0]:.3g} m at x0"
    )


def check_on_corridor(world: World, x: float, name: str = "position") -> None:
    """Raise ValueError unless ``x`` lies on [x0, x*] (within :data:`POSITION_TOLERANCE`)."""
    if not world.x0 - POSITION_TOLERANCE <= x <= world.x_star + POSITION_TOLERANCE:
        raise ValueError(f"{name} must lie on [x0, x*] = [{world.x0}, {world.x_star}]; got {x}")


def vision_sigma(world: World, x: ArrayLike) -> FloatArray:
    """Standard deviation s(x) = a * (x* - x)^n of one observation at ``x`` (0 at and past x*)."""
    distance = np.maximum(world.x_star - np.asarray(x, dtype=np.float64), 0.0)
    s = world.vision_a * distance**world.vision_n
    # 0**0 == 1 would make an n = 0 camera noisy at x*; the page says x* measures exactly.
    return np.where(distance > 0.0, s, 0.0)


def outcomes(world: World, mu: ArrayLike, sigma: ArrayLike, x: ArrayLike) -> Outcomes:
    """Closed-form outcome probabilities and unknown z-interval of observing at ``x``
    (:func:`~pacexec._model.belief.look_outcomes` with the noise s(x))."""
    return look_outcomes(world.robot_width, world.k, mu, sigma, vision_sigma(world, x))


def pass_cost(world: World, x: ArrayLike) -> FloatArray:
    """Time to go from ``x`` through the gate to the destination."""
    return (world.x_gate - np.asarray(x, dtype=np.float64) + world.l_after) / world.v_max


def detour_cost(world: World, x: ArrayLike) -> FloatArray:
    """Time to turn back from ``x``, pass x0 and take the hallway to the destination."""
    return (np.asarray(x, dtype=np.float64) - world.x0 + world.l_detour) / world.v_max


def look_cost(
    world: World, x_from: ArrayLike, x: ArrayLike, p_pass: ArrayLike, p_imp: ArrayLike
) -> FloatArray:
    """Drive from ``x_from`` to ``x``, observe, and act on a classified outcome.

    (x - x_from)/v_max + t_obs + p_pass pass(x) + p_imp detour(x): the cost of one look, the
    rule every plan and the optimal reference share. The unknown outcome (probability
    1 - p_pass - p_imp) is not included: what it costs is the caller's plan.
    """
    x_a = np.asarray(x, dtype=np.float64)
    travel = (x_a - np.asarray(x_from, dtype=np.float64)) / world.v_max
    return np.asarray(
        travel
        + world.t_obs
        + np.asarray(p_pass, dtype=np.float64) * pass_cost(world, x_a)
        + np.asarray(p_imp, dtype=np.float64) * detour_cost(world, x_a),
        dtype=np.float64,
    )


def feasible_cost(world: World, x: ArrayLike, p: ArrayLike) -> FloatArray:
    """F(x, b): move to x*, observe exactly, then pass (probability ``p = p(b)``) or detour."""
    p_a = np.asarray(p, dtype=np.float64)
    return look_cost(world, x, world.x_star, p_a, 1.0 - p_a)


def improvement_upper_bound(world: World, x: ArrayLike, p: ArrayLike) -> FloatArray:
    """dC_ub = F(x, b) - [p pass(x) + (1 - p) detour(x)]: perfect information at no cost."""
    p_a = np.asarray(p, dtype=np.float64)
    informed = p_a * pass_cost(world, x) + (1.0 - p_a) * detour_cost(world, x)
    return feasible_cost(world, x, p_a) - informed


def gate_destination(world: World) -> float:
    """Line coordinate of the destination reached through the gate [m]."""
    return world.x_gate + world.l_after


def detour_destination(world: World) -> float:
    """Line coordinate of the destination reached through the hallway [m]."""
    return world.x0 - world.l_detour


# -- the planner's candidates ------------------------------------------------------------
# The corridor's candidates for the plan forest: its grid on [x0, x*] (docs/model.md, section 2).
#
# The grid is ``count`` evenly spaced points from x0 to x* (x* last). A node at grid point x may
# look next at every grid point from x itself (a look again in place) up to the one before x*:
# points behind it never pay on a line, since every route from them leads back through x. On a
# line the travel to the next point folds into the pass term, (x' - x)/v_max + pass(x') = pass(x),
# so the table of passing via x' holds pass(x): the kernel then runs the very arithmetic it ran
# before the world seam (traces bit for bit).


@dataclass(frozen=True, slots=True, eq=False)
class CorridorSpace:
    """The corridor's :class:`~pacexec._model.candidates.CandidateSpace` (the comment above)."""

    world: World
    tables: CandidateTables

    @property
    def time_unit(self) -> float:
        """(x* - x0) / v_max."""
        return (self.world.x_star - self.world.x0) / self.world.v_max

    def point(self, index: int) -> float:
        """The grid point ``index`` [m]."""
        return float(self.tables.points[index])

    def first_looks(self, origin: float) -> IntArray:
        """The grid points at or ahead of ``origin`` (within the tolerance), x* at least."""
        x = self.tables.points
        first = int(np.searchsorted(x, origin - POSITION_TOLERANCE, side="left"))
        first = min(first, x.size - 1)
        return np.arange(first, x.size, dtype=np.intp)

    def distances_from(self, origin: float, indices: IntArray) -> FloatArray:
        """x - origin: the grid points of ``indices`` lie ahead of it."""
        return np.asarray(self.tables.points[indices] - origin, dtype=np.float64)

    def unpassed(self, position: float, indices: IntArray) -> NDArray[np.bool_]:
        """The grid points at or ahead of ``position`` (:meth:`World.ahead`)."""
        return self.world.ahead(position, self.tables.points[indices])

    def unpassed_after(
        self, position: float, indices: IntArray, heading: float | None, drive: float
    ) -> NDArray[np.bool_]:
        """The grid points still at or ahead of the robot after it drove ``drive`` metres on
        from ``position`` towards ``heading``, stopping there (within the tolerance); a robot
        standing (``heading`` None) or heading back passes nothing more."""
        if heading is None or heading < position - POSITION_TOLERANCE:
            drive = 0.0
        else:
            drive = min(drive, heading - position)
        return np.asarray(
            self.tables.points[indices] - position >= drive - POSITION_TOLERANCE, dtype=bool
        )

    def neighbours(self, index: int) -> IntArray:
        """The grid points before and after ``index``."""
        return np.asarray([j for j in (index - 1, index + 1) if 0 <= j < self.tables.n], np.intp)

    def hallway_time(self, position: float) -> float:
        """detour(position)."""
        return float(detour_cost(self.world, position))

    def exact_distance_from(self, origin: float) -> float:
        """x* - origin."""
        return float(self.tables.points[-1] - origin)

    def origin_point(self, origin: object, name: str) -> float:
        """``origin`` must be a line coordinate on [x0, x*]."""
        point = finite_number(origin, MAX_MAGNITUDE)
        if point is None:
            raise ValueError(f"{name} must be a finite number; got {origin!r}")
        check_on_corridor(self.world, point, name)
        return point


@functools.lru_cache(maxsize=64)
def corridor_space(world: World, count: int) -> CorridorSpace:
    """The corridor's candidates on a grid of ``count`` points (built once per world and
    count: every episode of a mission shares them)."""
    check_vision_on_grid(world, count)
    x = world.candidate_points(count)
    n = x.size
    counts = np.maximum(n - 1 - np.arange(n), 0)
    start = np.zeros(n + 1, dtype=np.intp)
    np.cumsum(counts, out=start[1:])
    owner = np.repeat(np.arange(n, dtype=np.intp), counts)
    action = np.arange(int(start[-1]), dtype=np.intp) - start[owner] + owner
    pass_ = pass_cost(world, x)
    tables = CandidateTables(
        points=x,
        noise=vision_sigma(world, x),
        pass_=pass_,
        detour=detour_cost(world, x),
        to_exact=world.x_star - x,
        action_start=start,
        action=action,
        action_distance=x[action] - x[owner],
        action_pass=pass_[owner],
    )
    return CorridorSpace(world, tables)
