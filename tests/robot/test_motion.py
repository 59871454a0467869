"""The robot protocol and the simulated robot on the line."""

from __future__ import annotations

import asyncio

import numpy as np
import pytest

from pacexec._clock import run
from pacexec._errors import ObservationError
from pacexec._model import World, detour_destination, gate_destination
from pacexec._robot import Robot, SimulatedRobot
from tests.support import at, on_virtual_clock, one_core_each

WORLD = World()


def robot(true_width: float = 0.8, seed: int = 7, position: float | None = None) -> SimulatedRobot:
    return SimulatedRobot(
        WORLD, true_width=true_width, rng=np.random.default_rng(seed), position=position
    )


class TestSimulatedRobot:
    """Position is integrated from the running loop's clock; arrival is exact."""

    def test_it_satisfies_the_robot_protocol(self) -> None:
        assert isinstance(robot(), Robot)

    def test_it_starts_at_x0_or_where_it_is_put(self) -> None:
        async def body() -> tuple[float, float]:
            return await robot().position(), await robot(position=3.0).position()

        assert on_virtual_clock(body) == (0.0, 3.0)

    def test_position_is_start_plus_speed_times_elapsed_time(self) -> None:
        async def body() -> list[float]:
            r = robot()
            eta = await r.move_to(5.0, 0.5)
            seen = [eta]
            for t in (4.0, 9.0):
                await at(t)
                seen.append(await r.position())
            return seen

        assert on_virtual_clock(body) == [10.0, 2.0, 4.5]

    def test_it_arrives_exactly_at_the_target_at_the_predicted_instant(self) -> None:
        async def body() -> tuple[float, float, float]:
            r = robot()
            await r.move_to(5.0, 0.5)
            end = await r.arrived()
            now = asyncio.get_running_loop().time()
            await at(100.0)
            return end, now, await r.position()

        assert on_virtual_clock(body) == (5.0, 10.0, 5.0)

    def test_it_can_be_retargeted_mid_move_from_where_it_is(self) -> None:
        async def body() -> tuple[float, float, float, float]:
            r = robot()
            await r.move_to(5.0, 0.5)
            await at(4.0)  # at 2.0
            eta = await r.move_to(1.0, 0.5)
            await at(5.0)
            midway = await r.position()
            end = await r.arrived()
            return eta, midway, end, asyncio.get_running_loop().time()

        assert on_virtual_clock(body) == (6.0, 1.5, 1.0, 6.0)

    def test_a_waiter_for_arrival_follows_a_retarget(self) -> None:
        async def body() -> tuple[float, float]:
            r = robot()
            await r.move_to(5.0, 0.5)
            waiter = asyncio.create_task(r.arrived())
            await at(2.0)
            await r.move_to(8.0, 1.0)  # from 1.0: 7 m at 1 m/s
            end = await waiter
            return end, asyncio.get_running_loop().time()

        assert on_virtual_clock(body) == (8.0, 9.0)

    def test_stop_halts_it_where_it_is(self) -> None:
        async def body() -> tuple[float, float, float]:
            r = robot()
            await r.move_to(5.0, 0.5)
            await at(3.0)
            stopped = await r.stop()
            await at(20.0)
            return stopped, await r.position(), await r.arrived()

        assert on_virtual_clock(body) == (1.5, 1.5, 1.5)

    def test_the_hallway_of_the_detour_lies_behind_x0(self) -> None:
        async def body() -> tuple[float, float]:
            r = robot(position=4.0)
            eta = await r.move_to(detour_destination(WORLD), 0.5)
            return eta, await r.arrived()

        assert on_virtual_clock(body) == (68.0, -30.0)
        assert (gate_destination(WORLD), detour_destination(WORLD)) == (15.5, -30.0)

    def test_a_gate_narrower_than_the_robot_stops_it_at_the_gate(self) -> None:
        async def body() -> tuple[float, float, float]:
            r = robot(true_width=0.6, position=10.0)
            eta = await r.move_to(gate_destination(WORLD), 0.5)
            return eta, await r.arrived(), asyncio.get_running_loop().time()

        assert on_virtual_clock(body) == (1.0, 10.5, 1.0)

    def test_a_gate_wider_than_the_robot_lets_it_through(self) -> None:
        async def body() -> float:
            r = robot(true_width=0.71, position=10.0)
            await r.move_to(gate_destination(WORLD), 0.5)
            return await r.arrived()

        assert on_virtual_clock(body) == 15.5

    def test_speed_must_be_positive(self) -> None:
        async def body() -> None:
            await robot().move_to(5.0, 0.0)

        with pytest.raises(ValueError, match=r"speed must be positive and finite; got 0\.0"):
            on_virtual_clock(body)

    def test_its_odometer_counts_every_move_to_its_end(self) -> None:
        async def body() -> tuple[float, float]:
            r = robot()
            await r.move_to(5.0, 0.5)
            await at(4.0)  # 2 m in 4 s
            await r.move_to(0.0, 1.0)  # 2 m back in 2 s
            await r.arrived()
            return r.distance, r.moving_time

        assert on_virtual_clock(body) == (4.0, 6.0)


class TestObserve:
    """z = w + e with e ~ N(0, s(x)^2) from the mission's generator; observing takes time."""

    def test_it_takes_the_observation_time_and_draws_from_the_given_generator(self) -> None:
        async def body() -> tuple[float, float]:
            r = robot(true_width=0.8, seed=7, position=6.0)
            z = await r.observe(2.0)
            return z, asyncio.get_running_loop().time()

        expected = 0.8 + 0.01 * 4.0**2 * np.random.default_rng(7).standard_normal()
        assert on_virtual_clock(body) == (expected, 2.0)

    def test_at_x_star_the_width_is_measured_exactly(self) -> None:
        async def body() -> float:
            return await robot(true_width=0.734, position=10.0).observe(2.0)

        assert on_virtual_clock(body) == 0.734

    def test_the_noise_stream_does_not_depend_on_where_it_observed_before(self) -> None:
        async def twice(first: float) -> float:
            r = robot(true_width=0.8, seed=3, position=first)
            await r.observe(0.0)
            await r.move_to(6.0, 1.0)
            await r.arrived()
            return await r.observe(0.0)

        a = on_virtual_clock(lambda: twice(10.0))
        b = on_virtual_clock(lambda: twice(2.0))
        assert a == b

    def test_observing_while_moving_is_an_error(self) -> None:
        async def body() -> None:
            r = robot()
            await r.move_to(5.0, 0.5)
            await r.observe(2.0)

        with pytest.raises(ObservationError, match="observe\\(\\) while moving"):
            on_virtual_clock(body)


class TestWallClock:
    """The same robot runs on the wall clock."""

    @one_core_each
    def test_it_moves_in_real_time(self) -> None:
        async def main() -> tuple[float, float]:
            r = robot()
            loop = asyncio.get_running_loop()
            began = loop.time()
            await r.move_to(0.05, 1.0)
            end = await r.arrived()
            return end, loop.time() - began

        end, took = run(main(), clock="wall")
        assert end == 0.05
        assert 0.04 <= took < 1.0
