"""A second world for the tests: an open floor, points as (x, y) pairs, straight paths.

Nothing here is the corridor: distances are Euclidean, "behind" has no meaning (nothing is
ever passed), and the strict consistency criterion of the model page, section 8, decides where
the robot may go: a point m is consistent with S when d(r, m) + d(m, c) <= d(r, c) + eps for
every c in S. Its candidates are given out of any order. With it the executive, the criteria,
the books and the robot calls run whole missions on points that are not floats.
"""

from __future__ import annotations

import asyncio
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from pacexec._model.limits import finite_number
from pacexec._model.space import Route
from pacexec._model.world import Belief

XY = tuple[float, float]

#: Points closer than this [m] are one point (section 8's eps).
EPS = 1e-6


@dataclass(frozen=True)
class FloorWorld:
    """An open floor: the robot starts at ``start``; a look from ``exact`` is exact; the gate's
    route ends at ``gate_goal`` and the hallway's at ``hallway_goal``."""

    start: XY = (0.0, 0.0)
    exact: XY = (8.0, 6.0)
    gate_goal: XY = (12.0, 9.0)
    hallway_goal: XY = (-20.0, 0.0)
    v_max: float = 0.5
    t_obs: float = 2.0
    robot_width: float = 0.7
    k: float = 2.0
    prior: Belief = Belief(0.75, 0.2)  # noqa: RUF009 - a frozen value
    vision_a: float = 0.01

    def as_point(self, value: object) -> XY | None:
        if not isinstance(value, tuple) or len(value) != 2:
            return None
        x, y = (finite_number(v) for v in value)
        return None if x is None or y is None else (x, y)

    def start_point(self) -> XY:
        return self.start

    def exact_point(self) -> XY:
        return self.exact

    def destination(self, route: Route) -> XY:
        return self.gate_goal if route == "gate" else self.hallway_goal

    def noise(self, point: XY) -> float:
        return self.vision_a * self.distance(point, self.exact) ** 2

    def distance(self, a: XY, b: XY) -> float:
        return math.hypot(b[0] - a[0], b[1] - a[1])

    def along(self, a: XY, b: XY, done: float, total: float) -> XY:
        f = done / total
        return (a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f)

    def same_point(self, a: XY, b: XY) -> bool:
        return self.distance(a, b) <= EPS

    def passed(self, position: XY, point: XY) -> bool:
        return False

    def consistent_target(
        self,
        position: XY,
        points: Sequence[XY],
        towards: XY | None,
        *,
        hallway: bool = False,
        regret: float = 0.0,
    ) -> XY:
        """The farthest point towards ``towards`` (else the nearest of ``points``) on a straight
        path to every point: on open floor, the nearest point of S when all of S lies on one
        ray from r beyond it, else r. The hallway's first step is the straight line to its
        destination, so with ``hallway`` that destination is one more point of S."""
        if hallway:
            points = (*points, self.destination("detour"))
        if not points:
            return position
        aim = (
            towards
            if towards is not None
            else min(points, key=lambda c: self.distance(position, c))
        )
        reach = min(self.distance(position, c) for c in points)
        length = self.distance(position, aim)
        if length <= EPS:
            return position
        if regret > 0.0:  # the extra path never falls along the ray: bisect where it crosses
            low, high = 0.0, length
            for _ in range(40):
                middle = 0.5 * (low + high)
                if (
                    self._extra(position, self.along(position, aim, middle, length), points)
                    <= regret
                ):
                    low = middle
                else:
                    high = middle
            return position if low <= EPS else self.along(position, aim, low, length)
        m = self.along(position, aim, reach, length)
        ok = all(
            self.distance(position, m) + self.distance(m, c) <= self.distance(position, c) + EPS
            for c in points
        )
        return m if ok else position

    def _extra(self, r: XY, m: XY, points: Sequence[XY]) -> float:
        """The largest extra path d(r, m) + d(m, c) - d(r, c) over ``points``."""
        return max(self.distance(r, m) + self.distance(m, c) - self.distance(r, c) for c in points)


class FloorRobot:
    """A robot on the floor: straight moves at a constant speed, integrated from the loop's
    clock; looks return the true width plus the world's noise."""

    def __init__(self, world: FloorWorld, *, true_width: float, rng: np.random.Generator) -> None:
        self.world = world
        self.true_width = true_width
        self.rng = rng
        self._a: XY = world.start
        self._b: XY = world.start
        self._t_a = 0.0
        self._t_b = 0.0
        self._arrival: asyncio.Future[XY] | None = None
        self._timer: asyncio.TimerHandle | None = None

    def _now(self) -> XY:
        now = asyncio.get_running_loop().time()
        if now >= self._t_b or self._t_b <= self._t_a:
            return self._b
        return self.world.along(self._a, self._b, now - self._t_a, self._t_b - self._t_a)

    async def position(self) -> XY:
        return self._now()

    async def move_to(self, target: XY, speed: float) -> float:
        loop = asyncio.get_running_loop()
        here = self._now()
        if self._timer is not None:
            self._timer.cancel()
        self._a, self._b, self._t_a = here, target, loop.time()
        self._t_b = self._t_a + self.world.distance(here, target) / speed
        if self._arrival is None or self._arrival.done():
            self._arrival = loop.create_future()
        self._timer = loop.call_at(self._t_b, self._arrive)
        return self._t_b

    def _arrive(self) -> None:
        if self._arrival is not None and not self._arrival.done():
            self._arrival.set_result(self._b)

    async def stop(self) -> XY:
        here = self._now()
        if self._timer is not None:
            self._timer.cancel()
        self._a = self._b = here
        self._t_b = self._t_a = asyncio.get_running_loop().time()
        self._arrive()
        return here

    async def arrived(self) -> XY:
        if self._arrival is None:
            return self._now()
        return await asyncio.shield(self._arrival)

    async def observe(self, duration: float) -> float:
        await asyncio.sleep(duration)
        s = self.world.noise(self._now())
        return float(self.true_width + (self.rng.normal(0.0, s) if s > 0 else 0.0))
