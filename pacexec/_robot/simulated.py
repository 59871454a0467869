"""A simulated robot on the gate world's line, integrated from the running loop's clock.

It speaks the :class:`~pacexec.Robot` protocol (:mod:`.protocol` draws the line's coordinates);
its observations are the model's vision, seeded by the generator it is given.
"""

from __future__ import annotations

import asyncio
import math

import numpy as np

from .._errors import ObservationError
from .._model.world import World, vision_sigma

__all__ = ["SimulatedRobot"]


class SimulatedRobot:
    """A robot on the line whose position is integrated from the running loop's clock.

    While moving from ``x_a`` (at time ``t_a``) towards ``x_b`` at speed ``v`` the robot is at
    ``x_a + v (now - t_a)`` in the direction of ``x_b``, clamped at ``x_b``; it arrives exactly
    at ``x_b`` at ``t_a + |x_b - x_a| / v``. The gate physically blocks a robot wider than the
    true width: a forward move through ``x_gate`` then ends at ``x_gate``.

    Observations return ``z = w + e`` with ``e ~ N(0, s(x)^2)`` drawn from ``rng``, the
    mission's seeded generator (nothing here seeds or uses global randomness).

    :attr:`distance` and :attr:`moving_time` are the robot's own odometer and motion clock, kept
    apart from the executive's bookkeeping so that tests can check one against the other.
    """

    def __init__(
        self,
        world: World,
        *,
        true_width: float,
        rng: np.random.Generator,
        position: float | None = None,
    ) -> None:
        self._world = world
        self._true_width = float(true_width)
        self._rng = rng
        self._x_a = float(world.x0 if position is None else position)
        self._t_a = 0.0
        self._x_b = self._x_a
        self._speed = 0.0
        self._t_b = 0.0
        self._timer: asyncio.TimerHandle | None = None
        self._arrival: asyncio.Future[float] | None = None
        self._observing = False
        # Set when the arrival timer fires: the loop may round a timer's instant to its clock's
        # resolution, so "now >= t_b" alone could leave the robot a hair short of its target.
        self._done = True
        self._distance = 0.0
        self._moving_time = 0.0

    @property
    def distance(self) -> float:
        """Metres driven so far, counting the current move to its end."""
        return self._distance + abs(self._x_b - self._x_a)

    @property
    def moving_time(self) -> float:
        """Seconds spent moving so far, counting the current move to its end."""
        return self._moving_time + max(self._t_b - self._t_a, 0.0)

    # -- the Robot protocol ----------------------------------------------------------------

    async def position(self) -> float:
        return self._now_position()

    async def move_to(self, target: float, speed: float) -> float:
        if not 0.0 < speed < math.inf:
            raise ValueError(f"speed must be positive and finite; got {speed!r}")
        if not math.isfinite(target):
            raise ValueError(f"target must be a finite position; got {target!r}")
        if self._observing:
            raise RuntimeError("move_to() while observing")
        now = self._loop().time()
        self._settle(now)
        end = self._blocked_end(self._x_a, float(target))
        self._x_b = end
        self._speed = float(speed)
        self._t_b = now + abs(end - self._x_a) / self._speed
        self._schedule()
        return self._t_b

    async def stop(self) -> float:
        now = self._loop().time()
        self._settle(now)
        self._x_b = self._x_a
        self._t_b = now
        self._schedule()
        return self._x_a

    async def arrived(self) -> float:
        if self._arrival is None or self._arrival.done():
            return self._now_position()
        # shield: a caller's deadline must not cancel the future other waiters share.
        return await asyncio.shield(self._arrival)

    async def observe(self, duration: float) -> float:
        if not 0.0 <= duration < math.inf:
            raise ValueError(f"duration must be finite and >= 0; got {duration!r}")
        now = self._loop().time()
        if self._moving(now):
            raise ObservationError(
                f"observe() while moving: at {self._now_position()} heading for {self._x_b}"
            )
        self._settle(now)  # the noise depends on where the robot stands now
        self._observing = True
        try:
            await asyncio.sleep(duration)
        finally:
            self._observing = False
        s = float(vision_sigma(self._world, self._x_a))
        # Always draw, even when s == 0, so the noise stream does not depend on where the
        # robot happened to observe before.
        return self._true_width + s * float(self._rng.standard_normal())

    # -- internals -------------------------------------------------------------------------

    @staticmethod
    def _loop() -> asyncio.AbstractEventLoop:
        return asyncio.get_running_loop()

    def _moving(self, now: float) -> bool:
        return not self._done and self._x_b != self._x_a and now < self._t_b

    def _now_position(self) -> float:
        return self._position_at(self._loop().time())

    def _position_at(self, now: float) -> float:
        if self._done or self._x_b == self._x_a or now >= self._t_b:
            return self._x_b
        step = self._speed * max(now - self._t_a, 0.0)
        if self._x_b > self._x_a:
            return min(self._x_a + step, self._x_b)
        return max(self._x_a - step, self._x_b)

    def _settle(self, now: float) -> None:
        """Make ``now`` the start of a new segment, accounting for the one that ends here."""
        x = self._position_at(now)
        self._distance += abs(x - self._x_a)
        self._moving_time += max(min(now, self._t_b) - self._t_a, 0.0)
        self._x_a = x
        self._t_a = now

    def _blocked_end(self, start: float, target: float) -> float:
        gate = self._world.x_gate
        blocked = self._true_width <= self._world.robot_width
        if blocked and start <= gate < target:
            return gate
        return target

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
            self._arrival.set_result(self._x_b)
