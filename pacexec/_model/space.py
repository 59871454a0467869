"""The world interface: everything the executive and its criteria know of a world.

A world is where the robot's points live (the corridor's are floats on its line; a map's are
pairs), how far apart they are along the robot's paths, where a look measures exactly, where
the two routes end, how noisy a look is, and the geometry of consistency (docs/model.md, sections
5 and 8). The executive, the criteria, the motion books and the robot protocol are written
against :class:`WorldModel` only; :class:`~pacexec.World` (the corridor) is its first
implementation, and a test world on a graph its second (``tests/integration``).

The kernels of belief (the posterior after a look, and the classification of a belief) are the
same in every world, so they are written once, in :mod:`.belief` and :mod:`.classification`; a world
supplies only the noise of a look at a point and the classification's W and k.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal, Protocol, runtime_checkable

from typing_extensions import TypeVar

from .belief import Belief, posterior

__all__ = ["Point", "Route", "WorldModel", "at_or_past", "updated_belief"]

Point = TypeVar("Point", default=float)
"""A world's point type: ``float`` on the corridor's line (the default, so that ``CycleView``
alone means the corridor's), ``(x, y)`` on a map."""

Route = Literal["gate", "detour"]
"""How the robot reaches its destination: through the gate, or by the hallway."""


@runtime_checkable
class WorldModel(Protocol[Point]):
    """A world as the executive and the criteria see it (see the module docstring).

    Distances are path lengths [m] along the robot's shortest paths, times in seconds.
    """

    @property
    def v_max(self) -> float:
        """The robot's top speed [m/s]."""
        ...

    @property
    def t_obs(self) -> float:
        """The time of one observation [s]."""
        ...

    @property
    def robot_width(self) -> float:
        """W [m]: the robot passes the gate iff its width exceeds W."""
        ...

    @property
    def k(self) -> float:
        """The confidence multiplier of the classification."""
        ...

    @property
    def prior(self) -> Belief:
        """The belief about the gate's width before any look."""
        ...

    def as_point(self, value: object) -> Point | None:
        """``value`` (a robot's answer) as a point of this world, or None if it is not one."""
        ...

    def start_point(self) -> Point:
        """Where the robot starts."""
        ...

    def exact_point(self) -> Point:
        """Where a look measures the width exactly: the feasible plan's observation point."""
        ...

    def destination(self, route: Route) -> Point:
        """Where the mission ends by ``route``."""
        ...

    def noise(self, point: Point) -> float:
        """The standard deviation of one look from ``point`` [m] (0: exact)."""
        ...

    def distance(self, a: Point, b: Point) -> float:
        """The length of the robot's shortest path from ``a`` to ``b`` [m]."""
        ...

    def along(self, a: Point, b: Point, done: float, total: float) -> Point:
        """The point ``done / total`` (0..1) of the way along the shortest path from ``a`` to
        ``b`` (two numbers, not their ratio, so that a world keeps the precision of
        ``(b - a) * done / total``)."""
        ...

    def same_point(self, a: Point, b: Point) -> bool:
        """Whether ``a`` and ``b`` are one point (within the world's position tolerance)."""
        ...

    def passed(self, position: Point, point: Point) -> bool:
        """Whether a robot at ``position`` has gone past ``point`` (it lies behind it).

        On the corridor's line, points behind the robot; on a map, where "behind" has no
        meaning, never.
        """
        ...

    def consistent_target(
        self,
        position: Point,
        points: Sequence[Point],
        towards: Point | None,
        *,
        hallway: bool = False,
        regret: float = 0.0,
    ) -> Point:
        """The farthest point from ``position`` on a shortest path to every one of ``points``
        (not passed), heading ``towards`` a preferred point of them; ``position`` itself when
        no motion agrees with all (the strict criterion, docs/model.md sections 5 and 8).
        With ``hallway`` the hallway taken from ``position`` without looking is one of them
        too: the path must also be on its way (docs/model.md, section 10).

        ``regret`` [m] relaxes "on a shortest path" to "costs every one of them at most this
        much extra path": m qualifies when d(r, m) + d(m, c) - d(r, c) <= regret for every c
        (the bounded-regret criterion; 0 is the strict one). The extra path never shrinks as
        m moves on along a shortest path from r, so the points that qualify are a prefix of it
        and the target is where the prefix ends."""
        ...


def updated_belief(belief: Belief, z: float, noise: float) -> Belief:
    """The belief after measuring ``z`` with standard deviation ``noise`` (0: an exact look;
    a world gives the noise of a look from a point, :meth:`WorldModel.noise`)."""
    mu1, s1 = posterior(belief.mu, belief.sigma, z, noise)
    return Belief(float(mu1), float(s1))


def at_or_past(world: WorldModel[Point], position: Point, point: Point) -> bool:
    """Whether a robot at ``position`` stands at ``point`` or has gone past it."""
    return world.same_point(position, point) or world.passed(position, point)
