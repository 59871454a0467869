"""What every simulated robot shares: motion timed by the running loop's clock, one arrival
future, the odometer, and looks that take their time standing.

A subclass supplies the geometry of its world (:class:`~.simulated.SimulatedRobot` a line,
:class:`~.map_robot.MapRobot` polylines on a map): where a move ends and how long it is, where
the robot is at an instant, and the noise of a look from where it stands. Everything about time
is here, once: a move commanded at ``t_a`` at speed ``v`` over ``length`` metres ends at
``t_a + length / v``, when a timer on the running loop fires and wakes whoever awaits
:meth:`~TimedRobot.arrived`. Nothing reads a clock but the running loop's.
"""

from __future__ import annotations

import asyncio
import math
from abc import ABC, abstractmethod
from typing import Generic

import numpy as np

from .._errors import ObservationError
from .._model.space import Point

__all__ = ["TimedRobot"]


class TimedRobot(ABC, Generic[Point]):
    """The timing of a simulated robot's moves and looks (see the module's docstring).

    Observations return ``z = w + e`` with ``e ~ N(0, s^2)`` drawn from ``rng``, the mission's
    seeded generator, for the noise ``s`` of a look from where the robot stands.

    :attr:`distance` and :attr:`moving_time` are the robot's own odometer and motion clock, kept
    apart from the executive's bookkeeping so that tests can check one against the other.
    """

    def __init__(self, *, true_width: float, rng: np.random.Generator) -> None:
        self._true_width = float(true_width)
        self._rng = rng
        self._t_a = 0.0
        self._speed = 0.0
        self._t_b = 0.0
        self._timer: asyncio.TimerHandle | None = None
        self._arrival: asyncio.Future[Point] | None = None
        self._observing = False
        # Set when the arrival timer fires: the loop may round a timer's instant to its clock's
        # resolution, so "now >= t_b" alone could leave the robot a hair short of its target.
        self._done = True
        self._distance = 0.0
        self._moving_time = 0.0

    # -- the geometry a subclass supplies ----------------------------------------------------

    @abstractmethod
    def _position_at(self, now: float) -> Point:
        """Where the robot is at loop time ``now`` on the current move."""

    @abstractmethod
    def _begin(self, target: Point) -> float:
        """Start a move from where the robot stands towards ``target`` (ending short of it if
        the way is blocked); return its length [m]."""

    @abstractmethod
    def _advance(self, now: float) -> float:
        """Make the position at ``now`` the start of the current move; return the metres
        driven since its old start."""

    @abstractmethod
    def _halt(self) -> Point:
        """End the current move where it started (the robot has just advanced to there)."""

    @abstractmethod
    def _remaining(self) -> float:
        """Metres from the current move's start to its end."""

    @abstractmethod
    def _end(self) -> Point:
        """Where the current move ends."""

    @abstractmethod
    def _noise_here(self) -> float:
        """The standard deviation of a look from where the robot stands (0: exact)."""

    def _check_target(self, target: Point) -> None:
        """Raise ValueError for a target no move can head for."""

    # -- odometer ----------------------------------------------------------------------------

    @property
    def distance(self) -> float:
        """Metres driven so far, counting the current move to its end."""
        return self._distance + self._remaining()

    @property
    def moving_time(self) -> float:
        """Seconds spent moving so far, counting the current move to its end."""
        return self._moving_time + max(self._t_b - self._t_a, 0.0)

    # -- the Robot protocol --------------------------------------------------------------------

    async def position(self) -> Point:
        return self._position_at(self._loop().time())

    async def move_to(self, target: Point, speed: float) -> float:
        if not 0.0 < speed < math.inf:
            raise ValueError(f"speed must be positive and finite; got {speed!r}")
        self._check_target(target)
        if self._observing:
            raise RuntimeError("move_to() while observing")
        now = self._loop().time()
        self._settle(now)
        self._speed = float(speed)
        length = self._begin(target)
        self._t_b = now + length / self._speed
        self._schedule()
        return self._t_b

    async def stop(self) -> Point:
        now = self._loop().time()
        self._settle(now)
        here = self._halt()
        self._t_b = now
        self._schedule()
        return here

    async def arrived(self) -> Point:
        if self._arrival is None or self._arrival.done():
            return self._position_at(self._loop().time())
        # shield: a caller's deadline must not cancel the future other waiters share.
        return await asyncio.shield(self._arrival)

    async def observe(self, duration: float) -> float:
        if not 0.0 <= duration < math.inf:
            raise ValueError(f"duration must be finite and >= 0; got {duration!r}")
        now = self._loop().time()
        if self._moving(now):
            raise ObservationError(
                f"observe() while moving: at {self._position_at(now)} heading for {self._end()}"
            )
        self._settle(now)  # the noise depends on where the robot stands now
        self._observing = True
        try:
            await asyncio.sleep(duration)
        finally:
            self._observing = False
        s = self._noise_here()
        # Always draw, even when s == 0, so the noise stream does not depend on where the
        # robot happened to observe before.
        e = float(self._rng.standard_normal())
        if not math.isfinite(s):
            raise ObservationError(f"the gate is not in sight from {self._position_at(now)}")
        return self._true_width + s * e

    # -- timing ----------------------------------------------------------------------------

    @staticmethod
    def _loop() -> asyncio.AbstractEventLoop:
        return asyncio.get_running_loop()

    def _moving(self, now: float) -> bool:
        return not self._done and self._remaining() > 0.0 and now < self._t_b

    def _settle(self, now: float) -> None:
        """Make ``now`` the start of a new segment, accounting for the one that ends here."""
        self._distance += self._advance(now)
        self._moving_time += max(min(now, self._t_b) - self._t_a, 0.0)
        self._t_a = now

    def _schedule(self) -> None:
        """(Re)arm the arrival timer for the current segment and wake waiters on arrival."""
        loop = self._loop()
        if self._timer is not None:
            self._timer.cancel()
            self._timer = None
        if self._arrival is None or self._arrival.done():
            self._arrival = loop.create_future()
        self._done = False
        if self._t_b <= loop.time():
            self._arrive()
        else:
            self._timer = loop.call_at(self._t_b, self._arrive)

    def _arrive(self) -> None:
        self._timer = None
        self._done = True
        if self._arrival is not None and not self._arrival.done():
            self._arrival.set_result(self._end())
