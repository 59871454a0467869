"""IR-SIM's robot behind the Robot protocol (the ``sim`` extra, in ``test`` too): the office
mission on it and on the ideal robot, the difference in mission time and where it comes from."""

from __future__ import annotations

import asyncio
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from pacexec import (
    IRSimRobot,
    MotionError,
    ObservationError,
    Robot,
    load_scenario,
    run,
)
from pacexec._edges.cli import main
from pacexec._edges.mission import Mission, RobotKind
from pacexec._executive.strategies import ConsistencyName
from pacexec._robot.follower import DriveLimits, PathFollower, predict_duration
from pacexec._robot.irsim_body import irsim_available
from pacexec._robot.irsim_robot import CLEARANCE
from tests.maps import shipped_world
from tests.support import at, on_virtual_clock

pytestmark = pytest.mark.skipif(
    not irsim_available(), reason="IR-SIM is not installed: pip install 'pacexec[sim]'"
)

XY = tuple[float, float]
MAPS = Path(__file__).resolve().parents[2] / "scenarios" / "maps"
OFFICE = shipped_world("office")
LIMITS = DriveLimits()
V = 0.5


def irsim_robot(**kwargs: Any) -> IRSimRobot:
    return IRSimRobot(OFFICE, true_width=0.9, rng=np.random.default_rng(3), **kwargs)


class TestMoves:
    def test_it_satisfies_the_protocol_and_arrives_exactly_at_its_target(self) -> None:
        target = (6.0, 4.5)  # straight ahead of the start, facing east

        async def body() -> tuple[float, XY, float, Any]:
            r = irsim_robot()
            assert isinstance(r, Robot)
            eta = await r.move_to(target, V)
            end = await r.arrived()
            return eta, end, asyncio.get_running_loop().time(), r

        eta, end, now, r = on_virtual_clock(body)

        length = 4.5
        assert end == target
        # Speeding up and braking cost a / 2 v^2 of each: v / (2 a) + v / (2 a brake) seconds.
        extra = V / (2 * LIMITS.a_max) + V / (2 * LIMITS.a_max * LIMITS.brake)
        assert now == pytest.approx(length / V + extra, abs=2 * LIMITS.dt)
        assert eta == pytest.approx(now, abs=2 * LIMITS.dt)
        assert r.breakdown["turning"] == 0.0
        assert sum(r.breakdown.values()) == pytest.approx(now - length / V, abs=1e-9)

    def test_a_target_behind_it_is_reached_by_turning_in_place_first(self) -> None:
        async def body() -> tuple[float, float, Any]:
            r = irsim_robot(heading=math.pi)  # facing west, the target east
            eta = await r.move_to((4.0, 4.5), V)
            await r.arrived()
            return eta, asyncio.get_running_loop().time(), r

        eta, now, r = on_virtual_clock(body)

        # It stands until it heads within turn_in_place of its way, turning at most omega_max.
        turn = (math.pi - LIMITS.turn_in_place) / LIMITS.omega_max
        assert r.breakdown["turning"] >= turn
        assert now >= 2.5 / V + turn
        assert abs(now - eta) < 1.0  # the estimate is good to well within the call deadline

    def test_mid_move_it_answers_a_point_of_its_path_and_stop_brakes_there(self) -> None:
        async def body() -> tuple[XY, XY, float, Any]:
            r = irsim_robot()
            await r.move_to((6.0, 4.5), V)
            await at(4.0)
            mid = await r.position()
            stopped = await r.stop()
            return mid, stopped, asyncio.get_running_loop().time(), r

        mid, stopped, now, r = on_virtual_clock(body)

        assert mid[1] == 4.5
        assert 1.5 + 1.5 < mid[0] < 1.5 + 2.0  # behind the ideal robot's 2 m (it sped up)
        assert stopped[0] > mid[0]
        # The braking distance, and the step under way when the stop came.
        assert stopped[0] - mid[0] <= V * V / (2 * LIMITS.a_max) + V * LIMITS.dt + 1e-9
        assert now - 4.0 <= V / LIMITS.a_max + LIMITS.dt
        assert r.body.velocity == (0.0, 0.0)

    def test_a_redirect_mid_move_starts_a_new_path_from_where_it_is(self) -> None:
        first, second = (6.0, 4.5), (5.0, 3.0)

        async def body() -> tuple[XY, XY, IRSimRobot]:
            r = irsim_robot()
            await r.move_to(first, V)
            await at(3.0)
            await r.move_to(second, V)
            mid = await r.position()
            return mid, await r.arrived(), r

        mid, end, r = on_virtual_clock(body)

        assert end == second
        assert mid[1] == 4.5
        assert mid[0] < first[0]
        # Every stepped second is path at v_max or one of the breakdown's extras.
        assert sum(r.breakdown.values()) == pytest.approx(r.moving_time - r.distance / V)
        assert r.breakdown["turning"] > 0.0  # it turned towards the second target
        # The new path turns 34 degrees where the robot is: turning onto it at speed would
        # swing it out by 0.06 m, beyond its clearance, so it brakes to rest along its old
        # path first and keeps to the paths it is given.
        assert r.max_cross_track < CLEARANCE  # within the body's clearance of its paths
        assert r.world.distance(mid, second) > 0.0

    @pytest.mark.parametrize("ahead", [0.0, 0.05, 0.15])
    def test_a_target_within_its_braking_distance_is_reached_exactly_from_behind(
        self, ahead: float
    ) -> None:
        async def body() -> tuple[float, XY, XY, float, IRSimRobot]:
            r = irsim_robot()
            await r.move_to((6.0, 4.5), V)
            await at(3.0)
            here = await r.position()
            target = (here[0] + ahead, here[1])
            eta = await r.move_to(target, V)
            end = await r.arrived()
            return eta, target, end, asyncio.get_running_loop().time(), r

        eta, target, end, now, r = on_virtual_clock(body)

        # it cannot stop within `ahead` at 0.5 m/s: it brakes on along its old path, turns
        # and comes back, which its estimate covers (the executive's deadline is built on it)
        assert end == target
        assert r.max_cross_track < CLEARANCE  # within the body's clearance of its paths
        assert r.breakdown["turning"] > 0.0
        assert now <= eta < now + 1.0  # an estimate that errs late, as the others do

    def test_it_does_not_look_while_moving(self) -> None:
        async def body() -> None:
            r = irsim_robot()
            await r.move_to((6.0, 4.5), V)
            await at(1.0)
            await r.observe(2.0)

        with pytest.raises(ObservationError, match="while moving"):
            on_virtual_clock(body)

    def test_a_body_wider_than_the_map_allows_collides_and_the_call_fails(self) -> None:
        # The map's free space keeps the path 0.35 m from the desks: a 0.6 m radius hits one.
        async def body() -> None:
            r = irsim_robot(clearance=-0.25)
            await r.move_to(OFFICE.destination("detour"), V)
            await r.arrived()

        with pytest.raises(MotionError, match="collided with obstacle"):
            on_virtual_clock(body)


def test_the_follower_gives_the_stretch_of_path_ahead_bends_included() -> None:
    follower = PathFollower(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]]), V, LIMITS)
    follower.locate(0.5, 0.01)  # its projection: (0.5, 0)
    assert follower.ahead(1.0).tolist() == [[0.5, 0.0], [1.0, 0.0], [1.0, 0.5]]
    assert follower.ahead(0.2).tolist() == [[0.5, 0.0], [0.7, 0.0]]
    assert follower.ahead(9.0).tolist() == [[0.5, 0.0], [1.0, 0.0], [1.0, 2.0]]  # its end
    assert follower.first_stand == 1.0  # the right angle at (1, 0) is a place to stand


def test_the_follower_predicts_a_straight_run_as_a_trapezoid() -> None:
    line = np.array([[0.0, 0.0], [10.0, 0.0]])
    up, down = V / LIMITS.a_max, V / (LIMITS.a_max * LIMITS.brake)
    expected = up + down + (10.0 - V * up / 2 - V * down / 2) / V
    assert predict_duration(line, 0.0, 0.0, V, LIMITS) == pytest.approx(expected)


class Calls:
    """The robot's arrival estimates and the instants its moves really ended."""

    def __init__(self, robot: Any) -> None:
        self.etas: list[float] = []
        self.ends: list[tuple[float, float]] = []  # (instant, the last estimate)
        move_to, arrived = robot.move_to, robot.arrived

        async def timed_move_to(target: XY, speed: float) -> float:
            eta: float = await move_to(target, speed)
            self.etas.append(eta)
            return eta

        async def timed_arrived() -> XY:
            end: XY = await arrived()
            self.ends.append((asyncio.get_running_loop().time(), self.etas[-1]))
            return end

        robot.move_to, robot.arrived = timed_move_to, timed_arrived


def office(p: float) -> Any:
    return load_scenario(MAPS / "office.yaml").with_p_passable(p)


def mission(
    robot: RobotKind,
    strategy: str,
    seed: int,
    p: float = 0.8,
    consistency: ConsistencyName | None = None,
) -> tuple[Any, Any, list[Any]]:
    events: list[Any] = []

    class Sink:
        def event(self, name: str, /, **fields: Any) -> None:
            events.append((name, fields))

    m = Mission(
        office(p), strategy=strategy, seed=seed, trace=Sink(), robot=robot, consistency=consistency
    )
    calls = Calls(m.robot)
    result = run(m.run())
    return result, (m.robot, calls), events


# hiding with the strict criterion: its decisions do not depend on how fast the robot got
# where it is (in this map it stands while it plans); with expected gain they do (below)
@pytest.mark.parametrize(("strategy", "seed"), [("sequential", 0), ("hiding", 1)])
def test_the_office_mission_on_irsim_takes_longer_by_what_its_drive_explains(
    strategy: str, seed: int
) -> None:
    ideal, _, _ = mission("ideal", strategy, seed, consistency="strict")
    real, (robot, calls), _ = mission("irsim", strategy, seed, consistency="strict")

    assert ideal.outcome == real.outcome == "normal"
    assert real.route == ideal.route
    assert [o.measurement for o in real.observations] == [o.measurement for o in ideal.observations]
    assert [o.position for o in real.observations] == [o.position for o in ideal.observations]
    # The same decisions; the difference is the drive's: turning, speeding up and braking.
    extra = real.mission_time - ideal.mission_time
    assert extra > 0.0
    assert extra == pytest.approx(sum(robot.breakdown.values()), abs=1e-6)
    assert robot.breakdown["following"] < 0.1 * extra
    assert robot.max_cross_track < 0.05  # the clearance: no collision
    # Every move ended well within the executive's deadline (estimate + call_timeout).
    timeout = office(0.8).executive.call_timeout
    assert calls.ends
    assert all(end - eta < 0.5 * timeout for end, eta in calls.ends)


def test_with_expected_gain_the_irsim_mission_looks_where_the_ideal_one_does() -> None:
    # the robot drives while it plans, so where it is at each report depends on its drive
    # and the times differ by more than the drive's breakdown; the looks and route do not
    ideal, _, _ = mission("ideal", "hiding", 1)
    real, (robot, _), _ = mission("irsim", "hiding", 1)

    assert ideal.consistency == real.consistency == "expected-gain"
    assert ideal.outcome == real.outcome == "normal"
    assert real.route == ideal.route
    assert [o.position for o in real.observations] == [o.position for o in ideal.observations]
    assert real.mission_time > ideal.mission_time
    # a redirect it cannot drive into at speed (a sharp turn, or a target within its braking
    # distance) brakes to rest along the old path first: the robot stays within its clearance
    # of the paths it is given (it strayed 0.20 m past such a target when it braked on the
    # new path instead)
    assert robot.max_cross_track < 0.05


def test_two_runs_on_irsim_give_the_same_trace() -> None:
    first = mission("irsim", "hiding", 2)
    second = mission("irsim", "hiding", 2)
    assert first[2] == second[2]
    assert first[0].mission_time == second[0].mission_time


def test_the_cli_runs_a_map_on_irsims_robot(capsys: pytest.CaptureFixture[str]) -> None:
    office_file = str(MAPS / "office.yaml")
    assert main([office_file, "--strategy", "sequential", "--json"]) == 0
    ideal = json.loads(capsys.readouterr().out)
    assert main([office_file, "--strategy", "sequential", "--robot", "irsim", "--json"]) == 0
    real = json.loads(capsys.readouterr().out)

    assert real["outcome"] == ideal["outcome"] == "normal"
    assert real["mission_time"] > ideal["mission_time"]
    assert main([str(MAPS.parent / "p040.yaml"), "--robot", "irsim"]) == 2
    assert "drives a map (world2d:) only" in capsys.readouterr().err


def test_the_deadlines_hold_even_at_a_tenth_of_a_second() -> None:
    # The robot's estimates err late, so arrived() and stop() answer before their deadlines
    # (estimate + call_timeout, and the rest of the move's estimate + call_timeout) however
    # short the timeout: the mission runs as with the default 5 s, with either criterion.
    def run_with(call_timeout: float, consistency: ConsistencyName | None) -> Any:
        tight = office(0.8).with_overrides(executive={"call_timeout": call_timeout})
        stops: list[Any] = []

        class Sink:
            def event(self, name: str, /, **fields: Any) -> None:
                if name == "stop":
                    stops.append(fields)

        m = Mission(
            tight,
            strategy="hiding",
            seed=2,
            robot="irsim",
            consistency=consistency,
            trace=Sink(),
        )
        return run(m.run()), stops

    for consistency in ("strict", None):
        (default, _), (tight, stops) = run_with(5.0, consistency), run_with(0.1, consistency)
        assert tight.outcome == "normal"
        assert tight.mission_time == default.mission_time
        # strict never stops this robot mid-move; hiding's own criterion does, once, while it
        # brakes along its old path after a redirect it could not drive into at speed
        assert len(stops) == (0 if consistency == "strict" else 1)


def test_a_scenario_names_irsims_robot_and_the_cli_can_override_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text = (MAPS / "office.yaml").read_text(encoding="utf-8") + "\nrobot: irsim\n"
    on_irsim = tmp_path / "office_irsim.yaml"
    on_irsim.write_text(text, encoding="utf-8")
    assert load_scenario(on_irsim).robot == "irsim"
    assert main([str(on_irsim), "--strategy", "sequential", "--json"]) == 0
    real = json.loads(capsys.readouterr().out)
    assert main([str(on_irsim), "--strategy", "sequential", "--robot", "ideal", "--json"]) == 0
    ideal = json.loads(capsys.readouterr().out)
    assert real["mission_time"] > ideal["mission_time"]  # turning and braking cost time
    assert Mission(load_scenario(on_irsim), strategy="sequential").robot.__class__ is IRSimRobot
