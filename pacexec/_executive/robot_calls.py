"""Calls to the robot, each within its deadline; a failure becomes a :class:`MissionError`.

Every call gets ``call_timeout`` seconds (None: no deadline); waiting for arrival gets the
predicted travel time on top, observing ``t_obs``. The stop sent on the way out of an abnormal
end gets :data:`HALT_TIMEOUT` when there is no call deadline, so a mission always ends.

Every answer must be a real number of at most :data:`MAX_MAGNITUDE` (a position, an arrival
time, a width): NaN, an infinity, 1e300 or anything else is the robot's fault, a
:class:`MotionError` (an :class:`ObservationError` for a width) that names the call and the
value, never a number the executive computes with.
"""

from __future__ import annotations

import asyncio
import numbers
from collections.abc import Awaitable

from .._errors import MissionError, MotionError, ObservationError, excerpt
from .._robot.protocol import Robot

__all__ = ["HALT_TIMEOUT", "MAX_MAGNITUDE", "RobotCalls"]

#: The deadline [s] of the stop sent on the way out when ``call_timeout`` is None.
HALT_TIMEOUT = 5.0

#: The largest number a robot may answer: a billion km, or 30,000 years of loop time.
MAX_MAGNITUDE = 1e12


class RobotCalls:
    """The robot's five coroutines with the executive's deadlines."""

    def __init__(self, robot: Robot, call_timeout: float | None) -> None:
        self.robot = robot
        self.call_timeout = call_timeout

    async def position(self) -> float:
        return await self._call("position", self.robot.position(), self.call_timeout)

    async def move_to(self, target: float, speed: float) -> float:
        """Command a move; returns the predicted arrival time on the loop's clock."""
        return await self._call(
            "move_to", self.robot.move_to(target, speed), self.call_timeout, "arrival time"
        )

    async def stop(self) -> float:
        return await self._call("stop", self.robot.stop(), self.call_timeout)

    async def halt(self) -> float:
        """The stop on the way out of an abnormal end (never without a deadline)."""
        timeout = HALT_TIMEOUT if self.call_timeout is None else self.call_timeout
        return await self._call("stop", self.robot.stop(), timeout)

    async def arrived(self, travel: float) -> float:
        """Wait for the move in progress, predicted to take ``travel`` more seconds."""
        return await self._call("arrived", self.robot.arrived(), self._on_top(travel))

    async def observe(self, t_obs: float) -> float:
        return await self._call(
            "observe", self.robot.observe(t_obs), self._on_top(t_obs), "width", ObservationError
        )

    def _on_top(self, expected: float) -> float | None:
        return None if self.call_timeout is None else expected + self.call_timeout

    @staticmethod
    async def _call(
        what: str,
        awaitable: Awaitable[object],
        deadline: float | None,
        answer: str = "position",
        error: type[MissionError] = MotionError,
    ) -> float:
        try:
            async with asyncio.timeout(deadline):
                value = await awaitable
        except TimeoutError as exc:
            raise error(f"robot.{what}() did not answer within {deadline:g} s") from exc
        except MissionError:
            raise
        except Exception as exc:
            raise error(f"robot.{what}() raised {type(exc).__name__}: {exc}") from exc
        number = _finite(value)
        if number is not None:
            return number
        raise error(
            f"robot.{what}() answered {excerpt(value)} as its {answer}; expected a finite "
            f"number of at most {MAX_MAGNITUDE:g} in size"
        )


def _finite(value: object) -> float | None:
    """``value`` as a float within :data:`MAX_MAGNITUDE`, or None (NaN, inf, True, "1", 1e300)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return None
    try:
        number = float(value)
    except OverflowError:  # an int beyond any float
        return None
    return number if abs(number) <= MAX_MAGNITUDE else None  # False for NaN
