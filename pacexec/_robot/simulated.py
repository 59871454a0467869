"""A simulated robot on the gate world's line, integrated from the running loop's clock.

It speaks the :class:`~pacexec.Robot` protocol (:mod:`.protocol` draws the line's coordinates);
its observations are the model's vision, seeded by the generator it is given.
"""

from __future__ import annotations

import math

import numpy as np

from .._model.world import World, vision_sigma
from .timed import TimedRobot

__all__ = ["SimulatedRobot"]


class SimulatedRobot(TimedRobot[float]):
    """A robot on the line whose position is integrated from the running loop's clock.

    While moving from ``x_a`` (at time ``t_a``) towards ``x_b`` at speed ``v`` the robot is at
    ``x_a + v (now - t_a)`` in the direction of ``x_b``, clamped at ``x_b``; it arrives exactly
    at ``x_b`` at ``t_a + |x_b - x_a| / v``. The gate physically blocks a robot wider than the
    true width: a forward move through ``x_gate`` then ends at ``x_gate``.

    Observations return ``z = w + e`` with ``e ~ N(0, s(x)^2)`` drawn from ``rng``, the
    mission's seeded generator (nothing here seeds or uses global randomness). The timing of
    moves and looks, and the odometer (:attr:`distance`, :attr:`moving_time`), are
    :class:`~.timed.TimedRobot`'s.
    """

    def __init__(
        self,
        world: World,
        *,
        true_width: float,
        rng: np.random.Generator,
        position: float | None = None,
    ) -> None:
        super().__init__(true_width=true_width, rng=rng)
        self._world = world
        self._x_a = float(world.x0 if position is None else position)
        self._x_b = self._x_a

    # -- the line's geometry (TimedRobot's hooks) --------------------------------------------

    def _check_target(self, target: float) -> None:
        if not math.isfinite(target):
            raise ValueError(f"target must be a finite position; got {target!r}")

    def _begin(self, target: float) -> float:
        self._x_b = self._blocked_end(self._x_a, float(target))
        return abs(self._x_b - self._x_a)

    def _advance(self, now: float) -> float:
        x = self._position_at(now)
        driven = abs(x - self._x_a)
        self._x_a = x
        return driven

    def _halt(self) -> float:
        self._x_b = self._x_a
        return self._x_a

    def _remaining(self) -> float:
        return abs(self._x_b - self._x_a)

    def _end(self) -> float:
        return self._x_b

    def _noise_here(self) -> float:
        return float(vision_sigma(self._world, self._x_a))

    def _position_at(self, now: float) -> float:
        if self._done or self._x_b == self._x_a or now >= self._t_b:
            return self._x_b
        step = self._speed * max(now - self._t_a, 0.0)
        if self._x_b > self._x_a:
            return min(self._x_a + step, self._x_b)
        return max(self._x_a - step, self._x_b)

    def _blocked_end(self, start: float, target: float) -> float:
        gate = self._world.x_gate
        blocked = self._true_width <= self._world.robot_width
        if blocked and start <= gate < target:
            return gate
        return target
