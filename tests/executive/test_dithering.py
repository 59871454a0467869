"""The two measures of dithering, on hand-made paths (pacexec._executive.dithering)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest

from pacexec import ExpectedGain, World, load_scenario, run_mission_sync
from pacexec._executive import STRATEGIES
from pacexec._executive.dithering import (
    Dithering,
    heading_reversals,
    measure_dithering,
    polyline_length,
)
from tests.maps import shipped_world

ROOT = Path(__file__).resolve().parents[2]


class TestHeadingReversals:
    def test_a_straight_line_and_a_right_angle_are_none(self) -> None:
        assert heading_reversals([(0, 0), (1, 0), (2, 0)]) == 0
        assert heading_reversals([(0, 0), (1, 0), (1, 1)]) == 0  # 90 degrees exactly

    def test_a_turn_over_90_degrees_is_one_and_a_u_turn_is_one(self) -> None:
        assert heading_reversals([(0, 0), (1, 0), (0.9, 1)]) == 1  # about 96 degrees
        assert heading_reversals([(0, 0), (1, 0), (0, 0)]) == 1

    def test_back_and_forth_counts_each_turn(self) -> None:
        assert heading_reversals([(0, 0), (1, 0), (0.5, 0), (2, 0)]) == 2

    def test_zero_length_and_tiny_pieces_carry_no_heading(self) -> None:
        # a stop (a repeated point) and a 0.1 mm sliver backwards between two pieces east
        assert heading_reversals([(0, 0), (1, 0), (1, 0), (0.9999, 0), (2, 0)]) == 0
        assert heading_reversals([(0, 0), (0, 0)]) == 0
        assert heading_reversals([(0, 0)]) == 0

    def test_the_corridor_s_line_positions_are_points_on_a_line(self) -> None:
        assert heading_reversals([0.0, 3.0, 2.0, 5.0]) == 2
        assert polyline_length([0.0, 3.0, 2.0, 5.0]) == 7.0


class TestTheSearchPath:
    def test_it_ends_where_the_last_look_began(self) -> None:
        # on the corridor: out to 4, back to 2, look there at t = 3, then on to 10
        path = [(0.0, 0.0), (2.0, 4.0), (3.0, 2.0), (5.0, 2.0), (9.0, 10.0)]
        got = measure_dithering(World(), path, [3.0], [2.0])
        assert got == Dithering(heading_reversals=1, search_path=6.0, search_shortest=2.0)
        assert got.search_path_ratio == 3.0

    def test_with_no_look_it_is_the_whole_path_and_its_ratio_nan(self) -> None:
        got = measure_dithering(World(), [(0.0, 0.0), (2.0, 1.0), (3.0, 0.0)], [], [])
        assert (got.heading_reversals, got.search_path) == (1, 2.0)
        assert math.isnan(got.search_shortest)
        assert math.isnan(got.search_path_ratio)

    def test_a_look_from_the_start_is_1_if_the_robot_stayed_else_inf(self) -> None:
        assert Dithering(0, 0.0, 0.0).search_path_ratio == 1.0
        assert Dithering(1, 2.0, 0.0).search_path_ratio == math.inf

    def test_on_a_map_it_follows_the_shortest_paths_round_the_obstacles(self) -> None:
        world = shipped_world("corner")
        start = world.start_point()
        far = world.exact_point()
        path = [(0.0, start), (10.0, far)]
        got = measure_dithering(world, path, [10.0], [far])
        assert got.search_path == pytest.approx(world.distance(start, far), abs=1e-9)
        assert got.search_path_ratio == pytest.approx(1.0)
        assert got.heading_reversals == 0  # the corner's bends are no reversal


class TestInAMission:
    def test_the_result_and_its_summary_carry_them(self) -> None:
        scenario = load_scenario(ROOT / "scenarios/default.yaml")
        result = run_mission_sync(scenario, strategy="hiding", seed=0)
        summary = result.summary()
        assert summary["heading_reversals"] == result.heading_reversals == 0
        assert summary["search_path"] == pytest.approx(2.5)
        assert summary["search_path_ratio"] == pytest.approx(1.0)

    @pytest.mark.slow
    def test_expected_gain_turns_round_on_the_office_map_only_when_turning_is_free(
        self,
    ) -> None:
        # issue 19's case: at p 0.9 on office_look it drove 7.5 cm past (6.0, 4.5), backed up
        # when p* became that point, then drove on to look from (6.5, 4.5): two reversals.
        # With the refinement priced (refining, off by default) the point just passed no
        # longer holds the robot, and the case does not arise, whatever turning costs.
        scenario = load_scenario(ROOT / "benchmarks/scenarios/office_look.yaml")
        scenario = scenario.with_p_passable(0.9)
        hiding = STRATEGIES["hiding"]
        reversals = {}
        for cost in (0.0, 1.0):
            for refining in (False, True):
                criterion = ExpectedGain(reversal=cost, refining=refining)
                strategy = dataclasses.replace(hiding, consistency=criterion)
                result = run_mission_sync(scenario, strategy=strategy, seed=0)
                reversals[cost, refining] = result.heading_reversals
        assert reversals == {(0.0, False): 2, (1.0, False): 0, (0.0, True): 0, (1.0, True): 0}
