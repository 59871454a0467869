"""The deadlines of the executive's robot calls: a stop gets the arrival's."""

from __future__ import annotations

import asyncio

import pytest

from pacexec import MotionError, run
from pacexec._executive.robot_calls import RobotCalls


class BrakingRobot:
    """A robot whose stop() answers once it has braked for ``braking`` seconds."""

    def __init__(self, braking: float) -> None:
        self.braking = braking

    async def position(self) -> float:
        return 0.0

    async def move_to(self, target: float, speed: float) -> float:
        return asyncio.get_running_loop().time()

    async def stop(self) -> float:
        await asyncio.sleep(self.braking)
        return 1.5

    async def arrived(self) -> float:
        return 1.5

    async def observe(self, duration: float) -> float:
        return 0.8


def stop(braking: float, travel: float, call_timeout: float | None = 0.1) -> float:
    calls = RobotCalls(BrakingRobot(braking), call_timeout, lambda value: value)  # type: ignore[arg-type, return-value]
    return run(calls.stop(travel))


def test_a_stop_may_take_the_rest_of_the_move_on_top_of_the_call_timeout() -> None:
    assert stop(braking=0.55, travel=0.5) == 1.5  # within 0.5 + 0.1 s


def test_a_stop_that_outlasts_the_move_and_the_timeout_is_a_motion_error() -> None:
    with pytest.raises(MotionError, match=r"robot.stop\(\) did not answer within 0.6 s"):
        stop(braking=0.65, travel=0.5)


def test_a_stop_with_no_move_under_way_gets_the_call_timeout_and_none_means_no_deadline() -> None:
    with pytest.raises(MotionError, match=r"within 0.1 s"):
        stop(braking=0.2, travel=0.0)
    assert stop(braking=30.0, travel=0.0, call_timeout=None) == 1.5
