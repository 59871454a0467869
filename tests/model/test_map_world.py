"""MapWorld: the executive's world on a 2-D map (docs/model.md, section 8), for one gate."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pacexec import World
from pacexec._model.map2d import MapWorld, ThroughGate
from pacexec._model.map2d.world import CONSISTENCY_EPS
from pacexec._model.space import WorldModel
from tests.maps import candidate_points, shipped_map, shipped_world

XY = tuple[float, float]


def consistent_with_all(world: MapWorld, r: XY, m: XY, members: list[XY]) -> bool:
    """Section 8's criterion, pair by pair through Map2D.distance (not MapWorld's search)."""
    d = world.map2d.distance
    return all(d(r, m) + d(m, c) <= d(r, c) + CONSISTENCY_EPS for c in members)


class TestTheWorldsPoints:
    def test_it_is_a_world_model_with_the_maps_constants_and_the_gates_prior(self) -> None:
        world = shipped_world("office")
        spec = world.map2d.spec

        assert isinstance(world, WorldModel)
        assert (world.v_max, world.t_obs, world.robot_width, world.k) == (
            spec.v_max, spec.t_obs, spec.robot_width, spec.k,
        )  # fmt: skip
        assert (world.prior.mu, world.prior.sigma) == world.map2d.prior(0)

    def test_the_start_the_exact_point_and_the_hallways_end_are_the_maps_points(self) -> None:
        world = shipped_world("corner")
        gate = world.map2d.gates[0]

        assert world.start_point() == tuple(world.map2d.start)
        assert world.exact_point() == tuple(gate.entry)
        assert world.destination("detour") == tuple(world.map2d.goal)
        assert type(world.destination("detour")) is tuple

    def test_the_gates_route_ends_at_the_goal_marked_as_reached_through_the_gap(self) -> None:
        world = shipped_world("corner")
        through = world.destination("gate")

        assert isinstance(through, ThroughGate)
        assert through == world.destination("detour")
        assert hash(through) == hash(world.destination("detour"))
        assert world.same_point(through, world.destination("detour"))

    def test_a_point_is_a_pair_of_finite_floats_and_a_through_gate_stays_one(self) -> None:
        world = shipped_world("office")
        through = world.destination("gate")

        assert world.as_point([1, 2.5]) == (1.0, 2.5)
        assert world.as_point(np.array([1.0, 2.0])) == (1.0, 2.0)
        assert world.as_point(through) is through
        assert [world.as_point(v) for v in ((1.0,), (1.0, math.nan), "ab", 3.0, None)] == [
            None, None, None, None, None,
        ]  # fmt: skip

    def test_nothing_on_a_map_is_ever_passed(self) -> None:
        world = shipped_world("corridor2d")

        assert not world.passed((6.0, 0.0), (2.0, 0.0))


class TestDistancesAndPaths:
    def test_distance_is_the_free_space_distance_with_the_gate_closed(self) -> None:
        world = shipped_world("office")
        start, goal = world.start_point(), world.destination("detour")

        assert world.distance(start, goal) == world.map2d.distance(start, goal)
        assert world.distance(start, goal) / world.v_max == pytest.approx(
            float(world.map2d.detour_cost(np.array(start))[0]), rel=1e-12
        )

    @pytest.mark.parametrize("name", ["office", "corner", "corridor2d"])
    def test_the_distance_to_the_gates_route_end_is_section_8s_pass_cost(self, name: str) -> None:
        world = shipped_world(name)
        for q in [world.start_point(), *candidate_points(world)[::7]]:
            pass_cost = float(world.map2d.pass_cost(np.array(q), world.gate)[0])

            assert world.distance(q, world.destination("gate")) / world.v_max == pytest.approx(
                pass_cost, rel=1e-12
            )

    def test_the_gates_route_runs_from_entry_to_exit_through_the_gap(self) -> None:
        world = shipped_world("office")
        gate = world.map2d.gates[0]
        line = world.path(world.start_point(), world.destination("gate"))
        rows = [tuple(p) for p in line]
        i = rows.index(tuple(gate.entry))

        assert rows[i + 1] == tuple(gate.exit)
        assert rows[-1] == world.destination("detour")
        assert float(np.sum(np.hypot(*np.diff(line, axis=0).T))) == pytest.approx(
            world.distance(world.start_point(), world.destination("gate")), rel=1e-12
        )

    def test_a_point_on_a_grown_corners_chord_where_the_robot_drives_has_finite_distances(
        self,
    ) -> None:
        """The path round the corner runs along the chords of the block's grown corner; a
        point on one must not lose the chord's vertices to rounding (it once saw none)."""
        world = shipped_world("corner")
        r, c = world.start_point(), (8.5, 3.5)
        total = world.distance(r, c)
        on_chord = world.along(r, c, 3.25, total)

        assert world.distance(on_chord, c) == pytest.approx(total - 3.25, abs=1e-12)

    @pytest.mark.parametrize("share", [0.0, 0.25, 0.5, 0.9, 1.0])
    def test_along_walks_the_shortest_path_so_the_two_parts_add_up(self, share: float) -> None:
        world = shipped_world("corner")
        a, b = world.start_point(), world.destination("detour")
        total = world.distance(a, b)
        m = world.along(a, b, share * total, total)

        assert world.distance(a, m) == pytest.approx(share * total, abs=1e-9)
        assert world.distance(a, m) + world.distance(m, b) == pytest.approx(total, abs=1e-9)

    def test_along_the_gates_route_half_way_has_half_the_route_behind_it(self) -> None:
        world = shipped_world("corridor2d")
        a, through = world.start_point(), world.destination("gate")
        total = world.distance(a, through)  # 15.5 m: x0 to the goal on the axis
        m = world.along(a, through, 0.9 * total, total)

        assert m == pytest.approx((0.9 * 15.5, 0.0), abs=1e-12)  # beyond the gate at 10.5


class TestVision:
    def test_a_look_is_exact_at_the_entry_and_as_noisy_as_the_maps_vision_elsewhere(
        self,
    ) -> None:
        world = shipped_world("office")
        q = candidate_points(world)[3]

        assert world.noise(world.exact_point()) == 0.0
        assert world.noise(q) == float(world.map2d.noise(np.array(q), 0)[0])
        assert 0.0 < world.noise(q) < math.inf

    def test_from_where_the_gate_is_out_of_sight_a_look_is_infinitely_noisy(self) -> None:
        world = shipped_world("corner")  # the start cannot see up the side corridor

        assert world.noise(world.start_point()) == math.inf


class TestOneGateOfSeveral:
    def test_the_first_gate_by_default_another_by_index_or_name(self) -> None:
        two = shipped_map("two_gates")
        second = two.gates[1]

        assert MapWorld(two).gate == 0
        assert MapWorld(two, 1).exact_point() == tuple(second.entry)
        assert MapWorld(two, second.name).gate == 1
        assert MapWorld(two, [second.name]).gate == 1

    def test_several_gates_at_once_are_refused_with_a_line_saying_so(self) -> None:
        with pytest.raises(NotImplementedError, match="one gate; got 2"):
            MapWorld(shipped_map("two_gates"), [0, 1])


class TestTheStrictCriterion:
    def test_with_no_points_the_robot_stays(self) -> None:
        world = shipped_world("office")

        assert world.consistent_target(world.start_point(), [], None) == world.start_point()

    def test_round_a_corner_every_candidate_lies_behind_the_robot_may_drive_to_it(
        self,
    ) -> None:
        world = shipped_world("corner")
        r, members = world.start_point(), candidate_points(world)
        target = world.consistent_target(r, members, members[0])

        assert world.distance(r, target) > 2.5  # the corner is 3 m on
        assert consistent_with_all(world, r, target, members)

    def test_candidates_on_both_sides_of_an_obstacle_leave_only_where_the_robot_is(
        self,
    ) -> None:
        world = shipped_world("office")
        r, members = world.start_point(), candidate_points(world)

        assert world.consistent_target(r, members, members[0]) == r

    def test_an_fss_in_two_clusters_leaves_only_where_the_robot_is_one_cluster_lets_it_go(
        self,
    ) -> None:
        """two_gates: one cluster of candidates in front of each gap, opposite ways from the
        start (section 8: "nothing but r may be consistent")."""
        two = shipped_map("two_gates")
        world = MapWorld(two)
        looks = two.observations
        south = sorted(set(looks.point[looks.gate == 0]) - set(looks.point[looks.gate == 1]))
        north = sorted(set(looks.point[looks.gate == 1]) - set(looks.point[looks.gate == 0]))
        points = candidate_points(world)
        cluster_s, cluster_n = [points[i] for i in south[::9]], [points[i] for i in north[::9]]
        r = world.start_point()
        both = [*cluster_s, *cluster_n]

        assert world.consistent_target(r, both, both[0]) == r
        one = world.consistent_target(r, cluster_s[:1], cluster_s[0])
        assert one == cluster_s[0]

    def test_the_hallway_heads_away_from_the_candidates_so_the_robot_stands(self) -> None:
        world = shipped_world("corner")
        r, members = world.start_point(), candidate_points(world)

        assert world.consistent_target(r, members[:5], members[0], hallway=True) == r

    def test_the_hallway_alone_lets_the_robot_drive_along_it(self) -> None:
        world = shipped_world("corner")
        r = world.start_point()
        target = world.consistent_target(r, [], None, hallway=True)

        assert target == world.destination("detour")

    def test_a_target_on_a_point_of_s_is_that_very_point(self) -> None:
        world = shipped_world("corridor2d")
        near, far = (4.0, 0.0), (8.0, 0.0)

        assert world.consistent_target((1.0, 0.0), [far, near], far) is near
        assert world.consistent_target((1.0, 0.0), [far], far) is far


class TestTheCorridorDrawnIn2D:
    """On corridor2d the strict criterion is section 5's 1-D rule."""

    LINE = World()

    @pytest.mark.parametrize("r", [0.0, 1.25, 3.0, 5.5, 9.5, 10.0])
    @pytest.mark.parametrize(("step", "count"), [(1, 1), (1, 3), (3, 2), (7, 3), (1, 21)])
    def test_the_target_is_the_nearest_point_ahead_as_in_1d(
        self, r: float, step: int, count: int
    ) -> None:
        """The FSS lies at or ahead of the robot (it never passes one of its points); given
        farthest first, so that the order of S does not decide."""
        world = shipped_world("corridor2d")
        ahead = [float(x) for x in self.LINE.candidate_points(21) if x >= r][::step][:count]
        ahead.reverse()
        expected = self.LINE.consistent_target(r, ahead, ahead[0])

        got = world.consistent_target((r, 0.0), [(x, 0.0) for x in ahead], (ahead[0], 0.0))

        assert got == (expected, 0.0)

    @pytest.mark.parametrize("r", [0.0, 4.0, 10.0])
    def test_with_the_hallway_the_robot_stands_as_in_1d(self, r: float) -> None:
        world = shipped_world("corridor2d")
        points = [(6.0, 0.0), (10.0, 0.0)]

        got = world.consistent_target((r, 0.0), points, points[0], hallway=True)

        assert got == (self.LINE.consistent_target(r, [6.0, 10.0], 6.0, hallway=True), 0.0)
