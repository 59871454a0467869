"""A simulated robot on a 2-D map: it follows shortest-path polylines at its commanded speed.

It speaks the :class:`~pacexec.Robot` protocol with points ``(x, y)``; its world is a
:class:`~pacexec._model.map2d.world.MapWorld`, whose :meth:`~.MapWorld.path` it follows (to the
gate's route's end, a :class:`~.ThroughGate`, through the gap) and whose vision it observes
with. The timing of moves and looks is :class:`~.timed.TimedRobot`'s, shared with the robot on
the line.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .._model.map2d.world import XY, MapWorld, ThroughGate, walk
from .timed import TimedRobot

__all__ = ["MapRobot"]


class MapRobot(TimedRobot[XY]):
    """A robot on a map whose position is integrated from the running loop's clock.

    A move from ``a`` (at time ``t_a``) towards ``b`` at speed ``v`` follows the world's
    shortest polyline from ``a`` to ``b``: at ``now`` the robot is ``v (now - t_a)`` metres
    along it, and it arrives exactly at ``b`` (the very point it was given, a
    :class:`~.ThroughGate` included, so the executive books the route it took) at
    ``t_a + length / v``. A redirect starts a new polyline from where the robot is. The gate
    blocks a robot too wide for its true width: a move along the gate's route then ends at the
    gate's entry, where the robot finds the gap too narrow (docs/model.md, section 8).

    A look returns ``z = w + e``, ``e ~ N(0, s_j(q)^2)`` from ``rng``; from where the gate is
    out of sight it raises :class:`~pacexec.ObservationError`.
    """

    def __init__(
        self,
        world: MapWorld,
        *,
        true_width: float,
        rng: np.random.Generator,
        position: XY | None = None,
    ) -> None:
        super().__init__(true_width=true_width, rng=rng)
        self._world = world
        start = world.start_point() if position is None else _checked(world, position)
        self._a: XY = start
        self._b: XY = start
        self._polyline: NDArray[np.float64] = np.asarray([start], dtype=np.float64)
        self._length = 0.0

    @property
    def world(self) -> MapWorld:
        """The map the robot drives on."""
        return self._world

    # -- the map's geometry (TimedRobot's hooks) ---------------------------------------------

    def _check_target(self, target: XY) -> None:
        _checked(self._world, target)

    def _begin(self, target: XY) -> float:
        world = self._world
        blocked = isinstance(target, ThroughGate) and self._true_width <= world.robot_width
        end = world.exact_point() if blocked else target
        self._b = end
        self._polyline = world.path(self._a, end)
        self._length = float(np.sum(np.hypot(*np.diff(self._polyline, axis=0).T)))
        return self._length

    def _advance(self, now: float) -> float:
        driven = self._driven(now)
        here = self._position_at(now)
        if driven >= self._length:
            self._polyline = np.asarray([self._b], dtype=np.float64)
            self._length = 0.0
        else:
            rest = _rest_of(self._polyline, driven)
            self._polyline = rest
            self._length -= driven
        self._a = here
        return driven

    def _halt(self) -> XY:
        self._b = self._a
        self._polyline = np.asarray([self._a], dtype=np.float64)
        self._length = 0.0
        return self._a

    def _remaining(self) -> float:
        return self._length

    def _end(self) -> XY:
        return self._b

    def _noise_here(self) -> float:
        return self._world.noise(self._a)

    def _driven(self, now: float) -> float:
        """Metres along the current polyline at ``now``."""
        if self._done or self._length == 0.0 or now >= self._t_b:
            return self._length
        return min(self._speed * max(now - self._t_a, 0.0), self._length)

    def _position_at(self, now: float) -> XY:
        driven = self._driven(now)
        if driven >= self._length:
            return self._b
        return walk(self._polyline, driven)


def _checked(world: MapWorld, point: object) -> XY:
    """``point`` as a point of the map, or ValueError."""
    value = world.as_point(point)
    if value is None:
        raise ValueError(f"expected a point (x, y) of finite floats; got {point!r}")
    return value


def _rest_of(polyline: NDArray[np.float64], driven: float) -> NDArray[np.float64]:
    """The part of ``polyline`` beyond ``driven`` metres, starting at the point there."""
    lengths = np.hypot(*np.diff(polyline, axis=0).T)
    ends = np.cumsum(lengths)
    beyond = int(np.searchsorted(ends, driven, side="right"))  # the segment driven is on
    here = np.asarray(walk(polyline, driven), dtype=np.float64)
    return np.vstack([here, polyline[beyond + 1 :]])
