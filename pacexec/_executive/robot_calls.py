"""Calls to the robot, each within its deadline; a failure becomes a :class:`MissionError`.

Every call gets ``call_timeout`` seconds (None: no deadline); waiting for arrival gets the
predicted travel time on top, observing ``t_obs``. The stop sent on the way out of an abnormal
end gets :data:`HALT_TIMEOUT` when there is no call deadline, so a mission always ends.
"""

from __future__ import annotations

import asyncio
from collections.abc import Awaitable
from typing import TypeVar

from .._errors import MissionError, MotionError, ObservationError
from .._robot.protocol import Robot

__all__ = ["HALT_TIMEOUT", "RobotCalls"]

T = TypeVar("T")

#: The deadline [s] of the stop sent on the way out when ``call_timeout`` is None.
HALT_TIMEOUT = 5.0


class RobotCalls:
    """The robot's five coroutines with the executive's deadlines."""

    def __init__(self, robot: Robot, call_timeout: float | None) -> None:
        self.robot = robot
        self.call_timeout = call_timeout

    async def position(self) -> float:
        return await self._call("position", self.robot.position(), self.call_timeout)

    async def move_to(self, target: float, speed: float) -> float:
        """Command a move; returns the predicted arrival time on the loop's clock."""
        return await self._call("move_to", self.robot.move_to(target, speed), self.call_timeout)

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
            "observe", self.robot.observe(t_obs), self._on_top(t_obs), ObservationError
        )

    def _on_top(self, expected: float) -> float | None:
        return None if self.call_timeout is None else expected + self.call_timeout

    @staticmethod
    async def _call(
        what: str,
        awaitable: Awaitable[T],
        deadline: float | None,
        error: type[MissionError] = MotionError,
    ) -> T:
        try:
            async with asyncio.timeout(deadline):
                return await awaitable
        except TimeoutError as exc:
            raise error(f"robot.{what}() did not answer within {deadline:g} s") from exc
        except MissionError:
            raise
        except Exception as exc:
            raise error(f"robot.{what}() raised {type(exc).__name__}: {exc}") from exc
