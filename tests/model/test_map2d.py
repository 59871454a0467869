"""The 2-D map (model page, section 8): free space, shortest paths, vision, candidates, refusals."""

from __future__ import annotations

import copy
import math
import re
from typing import Any

import numpy as np
import pytest
import shapely
from scipy.sparse.csgraph import shortest_path

from pacexec._errors import ScenarioError
from pacexec._model.map2d import Map2D, load_map2d, map_spec_from_dict
from pacexec._model.map2d.paths import segments_inside


def room_with_a_box(**changes: Any) -> dict[str, Any]:
    """A 10 m square room, a 2 m box in its middle, a gate from the box's top to the top wall:
    the way from the west to the east side is below the box (or through the gate)."""
    data: dict[str, Any] = {
        "boundary": [[0, 0], [10, 0], [10, 10], [0, 10]],
        "obstacles": [[[4, 4], [6, 4], [6, 6], [4, 6]]],
        "start": [1, 5],
        "goal": [9, 5],
        "gates": [{"name": "top", "jambs": [[5, 6], [5, 10]]}],
    }
    data.update(changes)
    return data


@pytest.fixture(scope="module")
def room() -> Map2D:
    return load_map2d(room_with_a_box())


def string_below_two_circles(
    p: np.ndarray, q: np.ndarray, c1: np.ndarray, c2: np.ndarray, r: float
) -> float:
    """The length of a taut string from p to q passing below two circles of radius r whose
    centres c1, c2 lie on one horizontal line (p west of c1, q east of c2): a tangent to each
    circle, an arc round each down to its lowest point, and the straight piece between them."""

    def one_side(outside: np.ndarray, centre: np.ndarray) -> float:
        d = float(np.linalg.norm(outside - centre))
        towards = math.atan2(*(outside - centre)[::-1])  # direction from the centre outwards
        # The tangent point on the lower side is acos(r / d) from that direction, turning
        # down (anticlockwise on the west side, clockwise on the east); the arc runs from there
        # to the lowest point, straight below the centre.
        turn = 1.0 if outside[0] < centre[0] else -1.0
        tangent_angle = towards + turn * math.acos(r / d)
        lowest_from_outside = abs(math.remainder(-math.pi / 2 - tangent_angle, 2 * math.pi))
        return math.sqrt(d * d - r * r) + r * lowest_from_outside

    return one_side(p, c1) + float(np.linalg.norm(c2 - c1)) + one_side(q, c2)


class TestDistances:
    def test_points_in_sight_of_each_other_are_a_straight_line_apart(self, room: Map2D) -> None:
        assert room.distance([1, 1], [9, 1]) == pytest.approx(8.0, rel=1e-12)
        assert room.distance([1, 1], [1, 9]) == pytest.approx(8.0, rel=1e-12)

    def test_a_thin_robot_goes_round_the_box_corners_by_the_hand_computed_length(self) -> None:
        thin = load_map2d(room_with_a_box(robot_width=2e-6))
        # (1, 5) -> (4, 4) -> (6, 4) -> (9, 5): two hypotenuses sqrt(3^2 + 1^2) and the side.
        assert thin.distance([1, 5], [9, 5]) == pytest.approx(2 + 2 * math.sqrt(10), rel=1e-5)

    def test_the_way_round_the_grown_box_is_tangents_and_arcs_less_the_chords_sag(
        self, room: Map2D
    ) -> None:
        r = room.spec.robot_width / 2
        exact = string_below_two_circles(
            np.array([1.0, 5.0]),
            np.array([9.0, 5.0]),
            np.array([4.0, 4.0]),
            np.array([6.0, 4.0]),
            r,
        )
        got = room.distance([1, 5], [9, 5])
        # Chords cut the grown corners: never longer than the true arcs, and close to them.
        assert exact - 2e-3 < got <= exact + 1e-12

    def test_distances_agree_with_a_brute_force_graph_over_every_free_space_vertex(
        self, room: Map2D
    ) -> None:
        vertices = shapely.get_coordinates(room.free_space)
        rng = np.random.default_rng(7)
        # Points drawn at random, and key points (candidates, start, goal, entry, exit) whose
        # distances come from the table built at load time.
        keys = room.points[:: max(1, len(room.points) // 10)]
        probes = np.vstack([_free_points(room, rng, 12), keys])
        nodes = np.vstack([vertices, probes])
        i, j = np.triu_indices(len(nodes), k=1)
        seen = segments_inside(room.graph.region, nodes[i], nodes[j])
        weights = np.zeros((len(nodes), len(nodes)))
        weights[i[seen], j[seen]] = np.hypot(*(nodes[i[seen]] - nodes[j[seen]]).T)
        brute = shortest_path(weights, method="D", directed=False)[len(vertices) :, len(vertices) :]
        np.testing.assert_allclose(room.distances(probes, probes), brute, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(
            room.distances(probes, keys), brute[:, -len(keys) :], rtol=1e-9, atol=1e-9
        )

    def test_random_pairs_keep_the_triangle_inequality(self, room: Map2D) -> None:
        rng = np.random.default_rng(11)
        points = _free_points(room, rng, 30)
        d = room.distances(points, points)
        assert np.all(np.isfinite(d))
        # d[a, c] <= d[a, b] + d[b, c] for every triple.
        assert np.all(d[:, None, :] <= d[:, :, None] + d[None, :, :] + 1e-9)

    def test_the_path_is_as_long_as_the_distance_and_stays_in_free_space(self, room: Map2D) -> None:
        rng = np.random.default_rng(3)
        points = _free_points(room, rng, 20)
        for a, b in zip(points[:10], points[10:], strict=True):
            path = room.path(a, b)
            np.testing.assert_array_equal(path[0], a)
            np.testing.assert_array_equal(path[-1], b)
            length = float(np.sum(np.hypot(*np.diff(path, axis=0).T)))
            assert length == pytest.approx(room.distance(a, b), rel=1e-12)
            assert segments_inside(room.graph.region, path[:-1], path[1:]).all()

    def test_a_path_or_distance_asked_again_is_the_same_and_a_caller_cannot_change_it(
        self, room: Map2D
    ) -> None:
        a, b = np.array([1.0, 1.0]), np.array([9.0, 9.0])
        first = room.path(a, b)
        first[1] = (-1.0, -1.0)  # the caller's copy, not the map's
        again = room.path(a, b)
        assert again.tolist() != first.tolist()
        np.testing.assert_array_equal(again, room.path(tuple(a), tuple(b)))
        assert room.distance(a, b) == room.distance(a, b) == float(room.distances(a, b)[0, 0])

    def test_the_table_is_symmetric_with_a_zero_diagonal(self, room: Map2D) -> None:
        np.testing.assert_array_equal(room.table, room.table.T)
        np.testing.assert_array_equal(np.diag(room.table), 0.0)

    def test_a_point_off_the_key_points_is_measured_as_a_key_point_would_be(
        self, room: Map2D
    ) -> None:
        # A hair away from a candidate, the graph's answer is the candidate's row of the table.
        candidate = room.candidates[len(room.candidates) // 2]
        nudged = candidate + np.array([1e-12, 0.0])
        np.testing.assert_allclose(
            room.key_distances(nudged)[0], room.key_distances(candidate)[0], rtol=1e-9, atol=1e-9
        )

    def test_points_in_different_parts_of_free_space_have_no_path(self) -> None:
        # A wall from floor to ceiling at x = 7 cuts the east of the room off (the goal is
        # moved west of it, so the map still has a hallway).
        walled = load_map2d(
            room_with_a_box(
                obstacles=[
                    [[4, 4], [6, 4], [6, 6], [4, 6]],
                    [[7, 0], [7.2, 0], [7.2, 10], [7, 10]],
                ],
                goal=[6.5, 2],
            )
        )
        assert math.isinf(walled.distance([1, 5], [9, 5]))
        with pytest.raises(ValueError, match="no path"):
            walled.path([1, 5], [9, 5])


class TestGates:
    def test_the_normal_points_to_the_starts_side_and_entry_and_exit_lie_on_it(
        self, room: Map2D
    ) -> None:
        gate = room.gates[0]
        np.testing.assert_allclose(gate.midpoint, [5, 8])
        np.testing.assert_allclose(gate.normal, [-1, 0])
        np.testing.assert_allclose(gate.entry, [5 - room.spec.vision.d_exact, 8])
        np.testing.assert_allclose(gate.exit, [5 + room.spec.vision.d_exact, 8])
        assert gate.crossing == pytest.approx(2 * room.spec.vision.d_exact)

    def test_a_given_normal_is_taken_whatever_the_start_is_nearer(self) -> None:
        data = room_with_a_box()
        data["gates"][0]["normal"] = [3, 0.1]
        flipped = load_map2d(data)
        np.testing.assert_allclose(flipped.gates[0].normal, [1, 0])
        np.testing.assert_allclose(flipped.gates[0].entry, [5.5, 8])

    def test_the_prior_mean_comes_from_p_passable_as_in_1_d(self, room: Map2D) -> None:
        from pacexec._model.world import World

        mu0, sigma0 = room.prior("top")
        world = World(robot_width=room.spec.robot_width, sigma0=sigma0, p_passable=0.4)
        assert mu0 == pytest.approx(world.prior.mu, rel=1e-15)
        assert sigma0 == world.prior.sigma

    def test_pass_cost_is_to_the_entry_through_the_gap_and_from_the_exit_to_the_goal(
        self, room: Map2D
    ) -> None:
        gate = room.gates[0]
        q = np.array([[1.0, 5.0], [2.0, 8.5], [3.0, 1.0]])
        expected = (
            room.distances(q, gate.entry)[:, 0]
            + gate.crossing
            + room.distance(gate.exit, room.goal)
        ) / room.spec.v_max
        np.testing.assert_allclose(room.pass_cost(q, "top"), expected, rtol=1e-12)

    def test_the_hallway_is_the_route_with_every_gate_closed(self, room: Map2D) -> None:
        q = np.array([[1.0, 5.0], [2.0, 8.5]])
        np.testing.assert_allclose(
            room.detour_cost(q), room.distances(q, room.goal)[:, 0] / room.spec.v_max, rtol=1e-12
        )
        np.testing.assert_allclose(room.route_cost(q), room.detour_cost(q), rtol=1e-12)

    def test_an_open_gate_gives_the_better_of_passing_it_and_the_hallway(self, room: Map2D) -> None:
        q = np.array([[1.0, 5.0], [4.0, 8.5], [1.0, 1.0]])
        best = np.minimum(room.pass_cost(q, 0), room.detour_cost(q))
        np.testing.assert_allclose(room.route_cost(q, ["top"]), best, rtol=1e-12)

    def test_a_route_through_the_open_gate_crosses_it_along_entry_and_exit(
        self, room: Map2D
    ) -> None:
        near_the_gate = [4.0, 8.5]
        route = room.route(near_the_gate, ["top"])
        assert route.gates == (0,)
        gate = room.gates[0]
        rows = [tuple(p) for p in route.polyline]
        entry_at = rows.index(tuple(gate.entry))
        assert rows[entry_at + 1] == tuple(gate.exit)
        length = float(np.sum(np.hypot(*np.diff(route.polyline, axis=0).T)))
        assert length == pytest.approx(route.length, rel=1e-12)
        assert route.seconds == pytest.approx(float(room.route_cost(near_the_gate, [0])[0]))

    def test_a_gate_is_found_by_name_or_index_and_an_unknown_one_is_refused(
        self, room: Map2D
    ) -> None:
        assert room.gate_index("top") == room.gate_index(0) == 0
        with pytest.raises(KeyError, match="no gate named 'side'"):
            room.gate_index("side")
        with pytest.raises(IndexError):
            room.gate_index(1)


class TestVision:
    def test_a_point_straight_in_front_sees_the_gate_with_the_1_d_noise(self, room: Map2D) -> None:
        vision = room.spec.vision
        q = np.array([[2.0, 8.0]])
        assert room.visible(q, 0).tolist() == [True]
        assert room.noise(q, 0)[0] == pytest.approx(vision.a * (3.0 - vision.d_exact) ** vision.n)

    def test_a_slanted_view_divides_the_noise_by_the_angles_cosine(self, room: Map2D) -> None:
        vision = room.spec.vision
        q = np.array([[2.0, 6.5]])
        distance = math.hypot(3.0, 1.5)
        cosine = 3.0 / distance
        expected = vision.a * (distance - vision.d_exact) ** vision.n / cosine
        assert room.noise(q, 0)[0] == pytest.approx(expected, rel=1e-12)

    def test_within_d_exact_a_look_is_exact(self, room: Map2D) -> None:
        assert room.noise(room.gates[0].entry, 0)[0] == 0.0
        assert room.noise([4.7, 8.1], 0)[0] == 0.0

    def test_an_obstacle_between_blocks_the_view_and_the_gate_itself_does_not(self) -> None:
        data = room_with_a_box(
            obstacles=[
                [[4, 4], [6, 4], [6, 6], [4, 6]],
                [[2.5, 7.5], [3, 7.5], [3, 8.5], [2.5, 8.5]],
            ]
        )
        blocked = load_map2d(data)
        assert blocked.visible([[1.0, 8.0], [1.0, 9.5]], 0).tolist() == [False, True]

    def test_a_closed_gate_does_not_block_the_view_of_another(self) -> None:
        # Two gates in a row across the same gap's axis: the far one is seen through the near.
        data = room_with_a_box(
            obstacles=[
                [[4, 4], [6, 4], [6, 6], [4, 6]],
                [[7.9, 6], [8.1, 6], [8.1, 7.5], [7.9, 7.5]],
                [[7.9, 8.5], [8.1, 8.5], [8.1, 10], [7.9, 10]],
            ],
            gates=[
                {"name": "near", "jambs": [[5, 6], [5, 10]]},
                {"name": "far", "jambs": [[8, 7.5], [8, 8.5]], "normal": [-1, 0]},
            ],
        )
        two = load_map2d(data)
        assert two.visible([2.0, 8.0], "far").tolist() == [True]

    def test_range_and_angle_limit_what_is_seen(self) -> None:
        data = room_with_a_box(vision={"range": 3.0, "max_angle_deg": 45.0})
        narrow = load_map2d(data)
        # (2.5, 8): 2.5 m straight ahead; (1.5, 8): 3.5 m, out of range; (3, 5.9): 2 m ahead,
        # 2.1 m aside, 46 degrees; (3, 6.1): 44 degrees.
        points = [[2.5, 8.0], [1.5, 8.0], [3.0, 5.9], [3.0, 6.1]]
        assert narrow.visible(points, 0).tolist() == [True, False, False, True]
        assert np.isinf(narrow.noise(points, 0)[[1, 2]]).all()


class TestCandidates:
    def test_candidates_are_lattice_points_aligned_to_the_start_that_see_a_gate(
        self, room: Map2D
    ) -> None:
        offsets = (room.candidates - room.start) / room.spacing
        lattice = room.candidate_entry < 0
        np.testing.assert_allclose(offsets[lattice], np.round(offsets[lattice]), atol=1e-12)
        assert segments_inside(room.graph.region, room.candidates, room.candidates).all()
        sees = np.zeros(room.n_candidates, dtype=bool)
        for g in range(len(room.gates)):
            sees |= room.visible(room.candidates, g)
        assert sees.all()

    def test_no_lattice_point_that_sees_a_gate_is_left_out(self, room: Map2D) -> None:
        xs = np.arange(0.0, 10.01, room.spacing) + (room.start[0] % room.spacing)
        ys = np.arange(0.0, 10.01, room.spacing) + (room.start[1] % room.spacing)
        grid = np.array([[x, y] for y in ys for x in xs])
        inside = shapely.covers(room.graph.region, shapely.points(grid))
        sees = room.visible(grid, 0) & inside & np.isfinite(room.distances(room.start, grid)[0])
        offsets = (room.candidates - room.start) / room.spacing
        on_lattice = np.all(np.abs(offsets - np.round(offsets)) < 1e-9, axis=1)
        got = {tuple(p) for p in room.candidates[on_lattice]}
        assert got == {tuple(p) for p in grid[sees]}

    def test_the_order_is_rows_of_increasing_y_then_x_then_the_entries(self) -> None:
        # d_exact 0.6: the entry (4.4, 8) is no lattice point, so it comes last.
        off_lattice = load_map2d(room_with_a_box(vision={"d_exact": 0.6}))
        lattice = off_lattice.candidates[:-1]
        keys = [(y, x) for x, y in lattice]
        assert keys == sorted(keys)
        assert off_lattice.candidate_entry.tolist() == [-1] * len(lattice) + [0]
        np.testing.assert_allclose(off_lattice.candidates[-1], [4.4, 8.0], rtol=1e-15)

    def test_an_entry_on_a_lattice_point_is_that_candidate_not_a_second_one(
        self, room: Map2D
    ) -> None:
        at_entry = np.flatnonzero(np.all(room.candidates == room.gates[0].entry, axis=1))
        assert len(at_entry) == 1
        assert room.candidate_entry[at_entry[0]] == 0
        assert np.count_nonzero(room.candidate_entry >= 0) == 1

    def test_observations_are_every_candidate_and_gate_in_sight_with_its_noise(
        self, room: Map2D
    ) -> None:
        obs = room.observations
        assert len(obs) == room.n_candidates  # one gate, and every candidate sees it
        np.testing.assert_array_equal(obs.point, np.arange(room.n_candidates))
        np.testing.assert_allclose(obs.noise, room.noise(room.candidates, 0), rtol=1e-15)

    def test_key_points_are_the_candidates_start_goal_entries_and_exits_in_that_order(
        self, room: Map2D
    ) -> None:
        np.testing.assert_array_equal(room.points[: room.n_candidates], room.candidates)
        np.testing.assert_array_equal(room.points[room.start_index], room.start)
        np.testing.assert_array_equal(room.points[room.goal_index], room.goal)
        np.testing.assert_array_equal(room.points[room.entry_indices[0]], room.gates[0].entry)
        np.testing.assert_array_equal(room.points[room.exit_indices[0]], room.gates[0].exit)

    def test_the_spacing_sets_the_lattice(self) -> None:
        fine = load_map2d(room_with_a_box(), spacing=0.25)
        offsets = (fine.candidates - fine.start) / 0.25
        assert np.all(np.abs(offsets - np.round(offsets)) < 1e-9)
        assert fine.spacing == 0.25

    def test_a_spacing_that_is_no_positive_number_is_refused(self) -> None:
        with pytest.raises(ScenarioError, match="positive") as caught:
            load_map2d(room_with_a_box(), spacing=0.0)
        assert caught.value.field == "planner.spacing"


class TestBadMaps:
    @pytest.mark.parametrize(
        ("change", "field", "words"),
        [
            (
                {"boundary": [[0, 0], [10, 10], [10, 0], [0, 10]]},
                "world2d.boundary",
                "crosses itself",
            ),
            (
                {"obstacles": [[[4, 4], [6, 6], [6, 4], [4, 6]]]},
                "world2d.obstacles[0]",
                "crosses itself",
            ),
            ({"start": [5, 5]}, "world2d.start", "inside obstacles[0]"),
            ({"goal": [12, 5]}, "world2d.goal", "outside the boundary"),
            ({"start": [0.2, 5]}, "world2d.start", "robot_width / 2"),
            (
                {"gates": [{"name": "top", "jambs": [[5, 6], [5, 9.5]]}]},
                "world2d.gates[0].jambs[1]",
                "must lie on one",
            ),
            (
                {"obstacles": [[[4, 0], [6, 0], [6, 6], [4, 6]]]},
                "world2d.goal",
                "no hallway route",
            ),
            ({"vision": {"range": 0.3}}, "world2d.gates", "no candidate point sees a gate"),
            ({"gates": []}, "world2d.gates", "at least one gate"),
            ({"floor": 1}, "world2d.floor", "unknown field"),
            (
                {
                    "gates": [
                        {"name": "top", "jambs": [[5, 6], [5, 10]], "mu0": 1, "p_passable": 0.5}
                    ]
                },
                "world2d.gates[0].mu0",
                "not both",
            ),
            ({"vision": {"max_angle_deg": 90}}, "world2d.vision.max_angle_deg", "must lie in"),
            ({"robot_width": 0}, "world2d.robot_width", "must lie in"),
            ({"start": [1, "a"]}, "world2d.start", "finite numbers"),
        ],
    )
    def test_a_bad_map_is_refused_with_one_line_naming_the_field(
        self, change: dict[str, Any], field: str, words: str
    ) -> None:
        data = room_with_a_box(**copy.deepcopy(change))
        with pytest.raises(ScenarioError, match=re.escape(words)) as caught:
            load_map2d(data)
        assert caught.value.field == field
        assert "\n" not in str(caught.value)

    def test_a_missing_required_field_is_named(self) -> None:
        data = room_with_a_box()
        del data["goal"]
        with pytest.raises(ScenarioError, match="is required") as caught:
            map_spec_from_dict(data)
        assert caught.value.field == "world2d.goal"

    def test_an_entry_outside_free_space_says_which_gate_and_what_to_change(self) -> None:
        data = room_with_a_box(vision={"d_exact": 0.2})
        with pytest.raises(ScenarioError, match="d_exact") as caught:
            load_map2d(data)
        assert caught.value.field == "world2d.gates[0]"


def _free_points(world: Map2D, rng: np.random.Generator, count: int) -> np.ndarray:
    """``count`` points drawn uniformly in the start's part of free space."""
    xmin, ymin, xmax, ymax = world.boundary.bounds
    found: list[np.ndarray] = []
    while len(found) < count:
        p = rng.uniform([xmin, ymin], [xmax, ymax])
        reachable = np.isfinite(world.distance(world.start, p))
        if shapely.covers(world.free_space, shapely.points(p)) and reachable:
            found.append(p)
    return np.array(found)
