"""The simulated robot on a 2-D map: it follows the world's shortest polylines in loop time."""

from __future__ import annotations

import asyncio

import numpy as np
import pytest

from pacexec import MapRobot, ObservationError, Robot, ThroughGate
from pacexec._model.map2d.world import walk
from tests.maps import shipped_world
from tests.support import at, on_virtual_clock

XY = tuple[float, float]
CORNER = shipped_world("corner")
SPEED = 0.5


def robot(true_width: float = 0.95, seed: int = 7, position: XY | None = None) -> MapRobot:
    return MapRobot(
        CORNER, true_width=true_width, rng=np.random.default_rng(seed), position=position
    )


class TestMotionAlongPolylines:
    def test_it_satisfies_the_robot_protocol_and_starts_at_the_maps_start(self) -> None:
        r = robot()

        assert isinstance(r, Robot)
        assert on_virtual_clock(r.position) == CORNER.start_point()

    def test_mid_move_it_is_speed_times_elapsed_time_along_the_shortest_path(self) -> None:
        goal = CORNER.destination("detour")
        line = CORNER.path(CORNER.start_point(), goal)

        async def body() -> tuple[float, list[XY]]:
            r = robot()
            eta = await r.move_to(goal, SPEED)
            seen = []
            for t in (2.0, 9.0, 30.0):
                await at(t)
                seen.append(await r.position())
            return eta, seen

        eta, seen = on_virtual_clock(body)

        assert eta == pytest.approx(CORNER.distance(CORNER.start_point(), goal) / SPEED)
        assert seen == [pytest.approx(walk(line, SPEED * t)) for t in (2.0, 9.0, 30.0)]

    def test_it_arrives_exactly_at_the_target_at_the_predicted_instant(self) -> None:
        target = (8.5, 6.0)  # round the corner, up the side corridor

        async def body() -> tuple[float, XY, float]:
            r = robot()
            eta = await r.move_to(target, SPEED)
            end = await r.arrived()
            return eta, end, asyncio.get_running_loop().time()

        eta, end, now = on_virtual_clock(body)

        assert end == target
        assert now == pytest.approx(eta, abs=1e-9)  # the loop's clock resolution

    def test_a_redirect_starts_a_new_path_from_where_it_is(self) -> None:
        first, second = (8.5, 6.0), (1.0, 1.0)

        async def body() -> tuple[XY, XY, float, float]:
            r = robot()
            await r.move_to(first, SPEED)
            await at(4.0)
            here = await r.position()
            await r.move_to(second, SPEED)
            end = await r.arrived()
            return here, end, asyncio.get_running_loop().time(), r.distance

        here, end, now, driven = on_virtual_clock(body)
        back = CORNER.distance(here, second)

        assert here == pytest.approx(walk(CORNER.path(CORNER.start_point(), first), 4.0 * SPEED))
        assert end == second
        assert now == pytest.approx(4.0 + back / SPEED)
        assert driven == pytest.approx(4.0 * SPEED + back)

    def test_stop_halts_it_where_it_is(self) -> None:
        async def body() -> tuple[XY, XY, float]:
            r = robot()
            await r.move_to((8.5, 6.0), SPEED)
            await at(3.0)
            stopped = await r.stop()
            await at(10.0)
            return stopped, await r.position(), r.moving_time

        stopped, later, moving = on_virtual_clock(body)
        line = CORNER.path(CORNER.start_point(), (8.5, 6.0))

        assert stopped == later == pytest.approx(walk(line, 3.0 * SPEED))
        assert moving == 3.0

    def test_a_target_that_is_no_point_is_refused(self) -> None:
        async def body() -> None:
            await robot().move_to((1.0, float("nan")), SPEED)

        with pytest.raises(ValueError, match="finite floats"):
            on_virtual_clock(body)


class TestTheGatesRoute:
    def test_a_wide_enough_gate_lets_it_through_to_the_goal_in_the_pass_routes_time(
        self,
    ) -> None:
        through = CORNER.destination("gate")

        async def body() -> tuple[XY, float]:
            r = robot(true_width=0.95)
            await r.move_to(through, SPEED)
            return await r.arrived(), asyncio.get_running_loop().time()

        end, now = on_virtual_clock(body)

        assert isinstance(end, ThroughGate)
        assert now == pytest.approx(CORNER.distance(CORNER.start_point(), through) / SPEED)

    def test_a_gate_too_narrow_stops_it_at_the_entry(self) -> None:
        async def body() -> tuple[XY, float]:
            r = robot(true_width=0.6)
            await r.move_to(CORNER.destination("gate"), SPEED)
            return await r.arrived(), asyncio.get_running_loop().time()

        end, now = on_virtual_clock(body)
        entry = CORNER.exact_point()

        assert end == entry
        assert now == pytest.approx(CORNER.distance(CORNER.start_point(), entry) / SPEED)


class TestObserve:
    def test_at_the_entry_the_width_is_measured_exactly_in_the_observation_time(self) -> None:
        async def body() -> tuple[float, float]:
            r = robot(true_width=0.83, position=CORNER.exact_point())
            z = await r.observe(2.0)
            return z, asyncio.get_running_loop().time()

        assert on_virtual_clock(body) == (0.83, 2.0)

    def test_a_look_draws_the_maps_noise_from_the_given_generator(self) -> None:
        q = (8.5, 10.0)  # in the side corridor, 5 m short of the gate
        s = CORNER.noise(q)
        expected = 0.83 + s * float(np.random.default_rng(7).standard_normal())

        async def body() -> float:
            return await robot(true_width=0.83, position=q).observe(2.0)

        assert 0.0 < s < 1.0
        assert on_virtual_clock(body) == expected

    def test_from_where_the_gate_is_out_of_sight_a_look_fails(self) -> None:
        async def body() -> float:
            return await robot().observe(2.0)

        with pytest.raises(ObservationError, match="not in sight"):
            on_virtual_clock(body)

    def test_observing_while_moving_is_an_error(self) -> None:
        async def body() -> float:
            r = robot()
            await r.move_to((8.5, 6.0), SPEED)
            await at(1.0)
            return await r.observe(2.0)

        with pytest.raises(ObservationError, match="while moving"):
            on_virtual_clock(body)
