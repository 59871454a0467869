"""Numbers from a robot are checked at the boundary: NaN, inf or a non-number is a fault.

A robot (or the peer behind a TCP link) answering NaN or an infinity as a position, an arrival
time or a width ends the mission in a motion or observation fault whose cause names the call
and the value; the simulated robot refuses such targets and speeds itself.
"""

from __future__ import annotations

import asyncio
import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pacexec import AnytimePlanner, Executive, PlannerSettings, SimulatedRobot, World, run

WORLD = World(x_star=1.0, x_gate=1.05, l_after=0.5, l_detour=3.0, v_max=2.0, t_obs=0.05)
PLANNER = PlannerSettings(n_grid=5, n_bins=2, tau=0.001)
CALLS = ("position", "move_to", "stop", "arrived", "observe")


class Answering:
    """A simulated robot whose ``call`` answers ``value`` from its ``nth`` call on."""

    def __init__(self, call: str, value: Any, nth: int = 1) -> None:
        rng = np.random.default_rng(0)
        self.robot = SimulatedRobot(WORLD, true_width=0.9, rng=rng)
        self.call, self.value, self.nth, self.calls = call, value, nth, 0

    def __getattr__(self, name: str) -> Any:
        method = getattr(self.robot, name)
        if name != self.call:
            return method

        async def answer(*args: Any) -> Any:
            real = await method(*args)
            self.calls += 1
            return self.value if self.calls >= self.nth else real

        return answer


def mission(robot: Any) -> Any:
    planner = AnytimePlanner(WORLD, settings=PLANNER)
    return run(Executive(WORLD, robot, planner, "parallel", call_timeout=1.0).run())


class TestNonFiniteAnswers:
    """Each call's answer must be a finite number; what else comes is a fault naming it."""

    @pytest.mark.parametrize(
        ("call", "value", "error", "cause"),
        [
            ("position", math.nan, "MotionError", "robot.position() answered nan as its position"),
            (
                "move_to",
                math.inf,
                "MotionError",
                "robot.move_to() answered inf as its arrival time",
            ),
            (
                "move_to",
                math.nan,
                "MotionError",
                "robot.move_to() answered nan as its arrival time",
            ),
            ("arrived", -math.inf, "MotionError", "robot.arrived() answered -inf as its position"),
            ("observe", math.nan, "ObservationError", "robot.observe() answered nan as its width"),
            ("observe", "0.9", "ObservationError", "robot.observe() answered '0.9' as its width"),
            ("position", True, "MotionError", "robot.position() answered True as its position"),
            ("arrived", None, "MotionError", "robot.arrived() answered None as its position"),
        ],
    )
    def test_a_bad_number_ends_the_mission_in_a_fault_naming_it(
        self, call: str, value: Any, error: str, cause: str
    ) -> None:
        result = mission(Answering(call, value))
        assert result.outcome == "fault"
        assert result.cause.startswith(
            f"{error}: {cause}; expected a finite number of at most 1e+12"
        )

    def test_numpy_numbers_are_numbers(self) -> None:
        result = mission(Answering("position", np.float32(0.0), nth=10**9))
        assert result.outcome == "normal"

    @settings(max_examples=40, deadline=None)
    @given(
        call=st.sampled_from(CALLS),
        nth=st.integers(1, 6),
        value=st.one_of(
            st.floats(),
            st.floats(min_value=1e12, exclude_min=True),
            st.none(),
            st.booleans(),
            st.text(max_size=5),
            st.integers(-(10**400), 10**400),
            st.just(np.float64("nan")),
        ),
    )
    def test_any_answer_gives_a_finished_mission_with_finite_figures(
        self, call: str, nth: int, value: Any
    ) -> None:
        result = mission(Answering(call, value, nth))
        assert result.outcome in {"normal", "fault"}
        figures = (result.mission_time, result.distance, result.position)
        assert all(math.isfinite(x) for x in figures), (result.outcome, result.cause)
        assert all(math.isfinite(o.position) for o in result.observations)


class TestSimulatedRobotRefusesNonFiniteCommands:
    """``move_to(nan)`` no longer drives backwards: a non-finite target or speed is refused."""

    @pytest.mark.parametrize(
        ("target", "speed", "problem"),
        [
            (math.nan, 1.0, "target must be a finite position; got nan"),
            (math.inf, 1.0, "target must be a finite position; got inf"),
            (1.0, math.inf, "speed must be positive and finite; got inf"),
            (1.0, math.nan, "speed must be positive and finite; got nan"),
        ],
    )
    def test_a_non_finite_target_or_speed_is_a_value_error(
        self, target: float, speed: float, problem: str
    ) -> None:
        robot = SimulatedRobot(WORLD, true_width=0.9, rng=np.random.default_rng(0))

        async def main() -> float:
            with pytest.raises(ValueError, match=f"^{problem}$"):
                await robot.move_to(target, speed)
            return await robot.position()

        assert run(main()) == WORLD.x0

    def test_a_non_finite_observation_time_is_a_value_error(self) -> None:
        robot = SimulatedRobot(WORLD, true_width=0.9, rng=np.random.default_rng(0))
        with pytest.raises(ValueError, match="duration must be finite and >= 0; got inf"):
            run(robot.observe(math.inf))
        assert asyncio.iscoroutinefunction(robot.observe)
