"""Calls to the robot, each within its deadline; a failure becomes a :class:`MissionError`.

Every call gets ``call_timeout`` seconds (None: no deadline); waiting for arrival, and
stopping a move (a robot brakes), get the rest of the predicted travel time on top, observing
``t_obs``. The stop sent on the way out of an abnormal
end gets :data:`HALT_TIMEOUT` when there is no call deadline, so a mission always ends.

Every answer must be a real number of at most :data:`MAX_MAGNITUDE` (a position, an arrival
time, a width): NaN, an infinity, 1e300 or anything else is the robot's fault, a
:class:`MotionError` (an :class:`ObservationError` for a width) that names the call and the
value, never a number the executive computes with.
"""

from __future__ import annotations

import asyncio
from collections.abc import Awaitable, Callable
from typing import Generic, TypeVar

from .._errors import MissionError, MotionError, ObservationError, excerpt
from .._model.limits import MAX_MAGNITUDE, finite_number
from .._model.space import Point
from .._robot.protocol import Robot

__all__ = ["HALT_TIMEOUT", "MAX_MAGNITUDE", "RobotCalls"]

#: The deadline [s] of the stop sent on the way out when ``call_timeout`` is None.
HALT_TIMEOUT = 5.0

Answer = TypeVar("Answer")

#: What a robot's numeric answer must be (the error text says it).
A_NUMBER = f"a finite number of at most {MAX_MAGNITUDE:g} in size"


def _number(value: object) -> float | None:
    return finite_number(value, MAX_MAGNITUDE)


class RobotCalls(Generic[Point]):
    """The robot's five coroutines with the executive's deadlines.

    ``as_point`` reads a robot's answer as a point of its world (None: not one); the world's
    :meth:`~pacexec._model.space.WorldModel.as_point`.
    """

    def __init__(
        self,
        robot: Robot[Point],
        call_timeout: float | None,
        as_point: Callable[[object], Point | None],
        point_kind: str = A_NUMBER,
    ) -> None:
        self.robot = robot
        self.call_timeout = call_timeout
        self._as_point = as_point
        self._point_kind = point_kind

    async def position(self) -> Point:
        return await self._point("position", self.robot.position(), self.call_timeout)

    async def move_to(self, target: Point, speed: float) -> float:
        """Command a move; returns the predicted arrival time on the loop's clock."""
        return await self._call(
            "move_to", self.robot.move_to(target, speed), self.call_timeout, _number,
            "arrival time",
        )  # fmt: skip

    async def stop(self, travel: float = 0.0) -> Point:
        """Stop the move in progress, predicted to take ``travel`` more seconds. A robot that
        brakes (IR-SIM's) needs time to stand, about what the end of the move would have
        taken, so the deadline is the arrival's: ``travel`` + ``call_timeout``. (A short
        ``call_timeout`` may still be too short for a robot whose braking outlasts its own
        arrival estimate: IR-SIM's by 0.12 s in tests/robot/test_irsim_robot.py.)"""
        return await self._point("stop", self.robot.stop(), self._on_top(travel))

    async def halt(self) -> Point:
        """The stop on the way out of an abnormal end (never without a deadline)."""
        timeout = HALT_TIMEOUT if self.call_timeout is None else self.call_timeout
        return await self._point("stop", self.robot.stop(), timeout)

    async def arrived(self, travel: float) -> Point:
        """Wait for the move in progress, predicted to take ``travel`` more seconds."""
        return await self._point("arrived", self.robot.arrived(), self._on_top(travel))

    async def observe(self, t_obs: float) -> float:
        return await self._call(
            "observe", self.robot.observe(t_obs), self._on_top(t_obs), _number, "width",
            error=ObservationError,
        )  # fmt: skip

    def _on_top(self, expected: float) -> float | None:
        return None if self.call_timeout is None else expected + self.call_timeout

    async def _point(
        self, what: str, awaitable: Awaitable[object], deadline: float | None
    ) -> Point:
        return await self._call(
            what, awaitable, deadline, self._as_point, "position", kind=self._point_kind
        )

    @staticmethod
    async def _call(
        what: str,
        awaitable: Awaitable[object],
        deadline: float | None,
        read: Callable[[object], Answer | None],
        answer: str,
        *,
        error: type[MissionError] = MotionError,
        kind: str = A_NUMBER,
    ) -> Answer:
        try:
            async with asyncio.timeout(deadline):
                value = await awaitable
        except TimeoutError as exc:
            raise error(f"robot.{what}() did not answer within {deadline:g} s") from exc
        except MissionError:
            raise
        except Exception as exc:
            raise error(f"robot.{what}() raised {type(exc).__name__}: {exc}") from exc
        read_value = read(value)
        if read_value is not None:
            return read_value
        raise error(f"robot.{what}() answered {excerpt(value)} as its {answer}; expected {kind}")
