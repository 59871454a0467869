"""The shipped 2-D maps (scenarios/maps/): each loads and shows what its comment says; the
corridor drawn in 2-D is the 1-D world of section 1 exactly."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from pacexec._model import World, detour_cost, pass_cost, vision_sigma
from pacexec._model.map2d import Map2D, load_map2d

MAPS = Path(__file__).resolve().parents[2] / "scenarios" / "maps"
NAMES = ("office", "corner", "two_gates", "corridor2d")
#: The strict consistency criterion's slack (model page, section 8).
EPS = 1e-6


def read(name: str) -> dict[str, Any]:
    section: dict[str, Any] = yaml.safe_load((MAPS / f"{name}.yaml").read_text("utf-8"))["world2d"]
    return section


@pytest.fixture(scope="module")
def maps() -> dict[str, Map2D]:
    return {name: load_map2d(read(name)) for name in NAMES}


def consistent(world: Map2D, m: np.ndarray, members: np.ndarray) -> bool:
    """Section 8's strict criterion from the start: m is on a shortest path to every member."""
    r = world.start
    to_members = world.distances(r, members)[0]
    via_m = world.distance(r, m) + world.distances(m, members)[0]
    return bool(np.all(via_m <= to_members + EPS))


class TestShippedMaps:
    @pytest.mark.parametrize("name", NAMES)
    def test_each_map_loads_with_a_hallway_and_candidates(
        self, maps: dict[str, Map2D], name: str
    ) -> None:
        world = maps[name]
        assert np.isfinite(world.detour_cost(world.start)).all()
        assert world.n_candidates > 0
        assert len(world.observations) >= world.n_candidates
        assert np.isfinite(world.table[: world.start_index + 1, : world.start_index + 1]).all()

    def test_the_office_hallway_is_a_long_way_round_the_gap(self, maps: dict[str, Map2D]) -> None:
        office = maps["office"]
        through = office.pass_cost(office.start, "gap")[0]
        assert office.detour_cost(office.start)[0] > 1.5 * through

    def test_every_corner_candidate_lies_beyond_one_corner_the_robot_may_drive_to(
        self, maps: dict[str, Map2D]
    ) -> None:
        corner = maps["corner"]
        # The first bend of the path to any candidate is consistent with all of them.
        first_bend = corner.path(corner.start, corner.candidates[0])[1]
        block_corner = np.array([8.0, 2.0])  # the south-east corner of the block
        radius = corner.spec.robot_width / 2
        assert np.linalg.norm(first_bend - block_corner) == pytest.approx(radius, abs=1e-6)
        assert consistent(corner, first_bend, corner.candidates)

    def test_the_two_gates_candidates_form_two_clusters_with_nothing_consistent_between(
        self, maps: dict[str, Map2D]
    ) -> None:
        world = maps["two_gates"]
        obs = world.observations
        sees = np.zeros((world.n_candidates, len(world.gates)), dtype=bool)
        sees[obs.point, obs.gate] = True
        assert not (sees[:, 0] & sees[:, 1]).any()
        south, north = world.candidates[sees[:, 0]], world.candidates[sees[:, 1]]
        assert np.min(np.linalg.norm(south[:, None] - north[None, :], axis=2)) > 3.0
        # A step towards either cluster is inconsistent with the other one.
        both = np.vstack([south, north])
        for cluster in (south, north):
            step = world.path(world.start, cluster[0])[1]
            assert not consistent(world, step, both)


@pytest.fixture(scope="module")
def corridor(maps: dict[str, Map2D]) -> Map2D:
    return maps["corridor2d"]


@pytest.fixture(scope="module")
def grid() -> np.ndarray:
    """Section 1's 21 candidate points on [x0, x*]."""
    world = World()
    return np.linspace(world.x0, world.x_star, 21)


class TestRoutesOverTwoGates:
    def test_with_both_gates_open_the_route_takes_the_better_gap_or_the_hallway(
        self, maps: dict[str, Map2D]
    ) -> None:
        world = maps["two_gates"]
        q = world.candidates
        best = np.minimum.reduce(
            [world.pass_cost(q, "south"), world.pass_cost(q, "north"), world.detour_cost(q)]
        )
        np.testing.assert_allclose(world.route_cost(q, ["south", "north"]), best, rtol=1e-12)

    def test_a_gate_found_closed_at_its_entry_leaves_the_route_through_the_other(
        self, maps: dict[str, Map2D]
    ) -> None:
        world = maps["two_gates"]
        south = world.gates[world.gate_index("south")]
        onwards = world.route(south.entry, ["north"])
        assert onwards.gates == (world.gate_index("north"),)
        assert onwards.seconds < world.detour_cost(south.entry)[0]
        length = float(np.sum(np.hypot(*np.diff(onwards.polyline, axis=0).T)))
        assert length == pytest.approx(onwards.length, rel=1e-12)

    def test_passing_one_gate_with_the_other_open_costs_no_more_than_with_it_closed(
        self, maps: dict[str, Map2D]
    ) -> None:
        world = maps["two_gates"]
        q = world.candidates
        assert np.all(world.pass_cost(q, 0, [1]) <= world.pass_cost(q, 0) + 1e-12)
        route = world.pass_route(world.start, "north")
        assert route.seconds == pytest.approx(world.pass_cost(world.start, "north")[0], rel=1e-12)
        assert route.gates == (world.gate_index("north"),)


class TestCorridorDrawnIn2D:
    """Section 8's last paragraph: the default 1-D corridor, the same numbers."""

    def test_the_candidates_are_exactly_the_1_d_grid(
        self, corridor: Map2D, grid: np.ndarray
    ) -> None:
        np.testing.assert_array_equal(corridor.candidates[:, 0], grid)
        np.testing.assert_array_equal(corridor.candidates[:, 1], np.zeros(21))
        # x* is the gate's entry: the exact look.
        assert corridor.candidate_entry.tolist() == [-1] * 20 + [0]

    def test_moving_along_the_axis_is_the_1_d_distance(
        self, corridor: Map2D, grid: np.ndarray
    ) -> None:
        points = np.stack([grid, np.zeros(21)], axis=1)
        np.testing.assert_allclose(
            corridor.distances(points, points), np.abs(grid[:, None] - grid[None, :]), rtol=1e-9
        )

    def test_pass_and_detour_are_section_1s_formulas(
        self, corridor: Map2D, grid: np.ndarray
    ) -> None:
        world = World(p_passable=0.4)
        points = np.stack([grid, np.zeros(21)], axis=1)
        np.testing.assert_allclose(corridor.pass_cost(points, 0), pass_cost(world, grid), rtol=1e-9)
        np.testing.assert_allclose(
            corridor.detour_cost(points), detour_cost(world, grid), rtol=1e-9
        )

    def test_the_noise_of_a_look_is_the_1_d_cameras(
        self, corridor: Map2D, grid: np.ndarray
    ) -> None:
        world = World()
        obs = corridor.observations
        np.testing.assert_array_equal(obs.point, np.arange(21))
        np.testing.assert_allclose(obs.noise, vision_sigma(world, grid), rtol=1e-12, atol=0.0)

    def test_the_prior_and_the_numbers_are_the_1_d_defaults(self, corridor: Map2D) -> None:
        world = World(p_passable=0.4)
        mu0, sigma0 = corridor.prior(0)
        assert mu0 == pytest.approx(world.prior.mu, rel=1e-15)
        assert sigma0 == world.sigma0
        spec = corridor.spec
        assert (spec.v_max, spec.t_obs, spec.robot_width, spec.k) == (
            world.v_max,
            world.t_obs,
            world.robot_width,
            world.k,
        )
