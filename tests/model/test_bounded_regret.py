"""The bounded-regret consistency criterion: WorldModel.consistent_target(..., regret=B).

A point m qualifies when it costs every member c of S at most B in extra path,
d(r, m) + d(m, c) - d(r, c) <= B; B = 0 is the strict criterion. On a shortest path from r the
extra path never falls, so the target is where the qualifying prefix ends.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from pacexec import World
from pacexec._executive import STRATEGIES, Strategy
from tests.maps import candidate_points, shipped_world

XY = tuple[float, float]


class TestOnTheCorridor:
    def test_the_robot_may_pass_the_nearest_point_by_half_the_regret_towards_p_star(
        self,
    ) -> None:
        world = World()
        points = [4.0, 6.0, 8.0]
        assert world.consistent_target(1.0, points, 8.0) == 4.0  # strict
        assert world.consistent_target(1.0, points, 8.0, regret=1.0) == 4.5
        assert world.consistent_target(1.0, points, 5.0, regret=4.0) == 5.0  # no farther
        assert world.consistent_target(1.0, points, None, regret=4.0) == 4.0  # aim: nearest

    def test_with_the_hallway_behind_it_may_drive_half_the_regret_ahead(self) -> None:
        world = World()
        assert world.consistent_target(1.0, [4.0], 4.0, hallway=True) == 1.0  # strict
        assert world.consistent_target(1.0, [4.0], 4.0, hallway=True, regret=1.0) == 1.5


class TestOnAMap:
    @pytest.mark.parametrize("name", ["office", "corner"])
    @pytest.mark.parametrize("regret", [0.5, 2.0])
    def test_the_target_costs_no_member_more_than_the_regret_and_goes_farther_than_strict(
        self, name: str, regret: float
    ) -> None:
        world = shipped_world(name)
        rng = np.random.default_rng(7)
        candidates = candidate_points(world)
        r = world.start_point()
        for _ in range(6):
            picks = rng.choice(len(candidates), size=5, replace=False)
            points = [candidates[int(i)] for i in picks]
            towards = points[0]
            strict = world.consistent_target(r, points, towards)
            relaxed = world.consistent_target(r, points, towards, regret=regret)
            extra = max(
                world.distance(r, relaxed) + world.distance(relaxed, c) - world.distance(r, c)
                for c in points
            )
            assert extra <= regret + 1e-6
            assert world.distance(r, relaxed) >= world.distance(r, strict) - 1e-9
            # it heads for p*: on the way there, no farther
            on_the_way = world.distance(r, relaxed) + world.distance(relaxed, towards)
            assert on_the_way == pytest.approx(world.distance(r, towards), abs=1e-6)

    def test_a_tiny_regret_is_the_strict_target(self) -> None:
        world = shipped_world("office")
        points = candidate_points(world)[:6]
        r = world.start_point()
        strict = world.consistent_target(r, points, points[3])
        tiny = world.consistent_target(r, points, points[3], regret=1e-9)
        # Near r the extra path grows as t (1 - cos theta): a regret of 1e-9 m allows the
        # robot ~1e-5 m where the strict rule's eps (1e-6 m of extra path) allows none.
        assert math.dist(strict, tiny) <= 1e-3


class TestTheStrategy:
    def test_a_negative_or_infinite_regret_is_refused(self) -> None:
        hiding = STRATEGIES["hiding"]
        for bad in (-1.0, math.inf, math.nan):
            with pytest.raises(ValueError, match="regret"):
                Strategy("x", hiding.consistency, hiding.commitment, regret=bad)

    def test_every_built_in_strategy_is_strict(self) -> None:
        assert all(s.regret == 0.0 for s in STRATEGIES.values())
