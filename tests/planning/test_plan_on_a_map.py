"""The one plan forest plans on a 2-D map through the world's candidate tables.

The forest and its kernel know a world only through :class:`CandidateTables` (the seam of
docs/model.md, section 8: "the structure of the algorithm could be used unchanged"). The
corridor drawn in 2-D is the check that the tables mean what the corridor's do: its forest is
the 1-D forest to the bit, expansion after expansion, with the hallway allowed or not.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from pacexec._model.map2d import Map2D, MapWorld
from pacexec._model.map2d.candidates import map_space
from pacexec._model.world import World
from pacexec._planning.planner import AnytimeEpisode, AnytimePlanner, run_to_exhaustion
from pacexec._planning.plans.forest import PlanForest, PlanObservation
from pacexec._planning.report import CycleReport
from pacexec._planning.settings import PlannerSettings
from tests.maps import shipped_map

XY = tuple[float, float]


def built(name: str) -> Map2D:
    return shipped_map(name)


def start_of(name: str) -> XY:
    return MapWorld(built(name)).start_point()


def forest_on(name: str, *, detour_now: bool) -> PlanForest[XY]:
    world = MapWorld(built(name), detour_now=detour_now)
    return PlanForest(world, start_of(name), world.prior, settings=PlannerSettings(n_grid=21))


def planner_on(name: str, *, detour_now: bool) -> AnytimePlanner[XY]:
    world = MapWorld(built(name), detour_now=detour_now)
    return AnytimePlanner(world, settings=PlannerSettings(timing="none"))


def exhausted_on(
    name: str, *, detour_now: bool
) -> tuple[list[CycleReport[XY]], AnytimeEpisode[XY]]:
    planner = planner_on(name, detour_now=detour_now)
    return run_to_exhaustion(planner, start_of(name), planner.world.prior)


class TestTheCorridorDrawnIn2D:
    @pytest.mark.parametrize("detour_now", [False, True])
    def test_its_forest_is_the_corridors_forest_to_the_bit_at_every_expansion(
        self, detour_now: bool
    ) -> None:
        corridor = World(p_passable=0.4, detour_now=detour_now)
        line = PlanForest(corridor, 0.0, corridor.prior, settings=PlannerSettings(n_grid=21))
        drawn = forest_on("corridor2d", detour_now=detour_now)
        assert drawn.n_candidates == line.n_candidates == 21
        assert np.array_equal(drawn.cand_x[:, 0], line.cand_x)
        assert drawn.f_root == line.f_root
        steps = 0
        while line.open_counts().sum() > 0:
            assert np.array_equal(drawn.c_temp, line.c_temp), steps
            line.expand()
            drawn.expand()
            steps += 1
        assert np.array_equal(drawn.c_temp, line.c_temp)
        assert drawn.open_counts().sum() == 0
        assert steps >= 4  # the trees grew several levels before they closed


class TestTheOfficeMap:
    def test_every_candidate_sees_the_gate_and_the_entry_is_the_exact_look_last(self) -> None:
        world2d = built("office")
        space = map_space(world2d)
        t = space.tables
        assert np.array_equal(t.points[-1], world2d.gates[0].entry)
        assert t.noise[-1] == 0.0
        assert np.all(t.noise[:-1] > 0.0)
        # a node's next points are every noisy candidate, nearest first, itself first of all
        counts = t.action_count
        assert np.all(counts == t.n - 1)
        first = t.action[t.action_start[:-1][:-1]]
        assert np.array_equal(first, np.arange(t.n - 1))
        for i in (0, t.n // 2, t.n - 1):
            dist = t.action_distance[t.action_start[i] : t.action_start[i + 1]]
            assert np.all(np.diff(dist) >= 0.0)

    def test_refining_never_raises_a_plans_cost_and_the_plans_look_from_the_map(self) -> None:
        forest = forest_on("office", detour_now=False)
        before = forest.c_temp.copy()
        for _ in range(2):
            forest.expand()
            assert np.all(forest.c_temp <= before + 1e-12)
            before = forest.c_temp.copy()
        best = int(np.argmin(forest.c_temp))
        plan = forest.plan(best)
        assert isinstance(plan.root, PlanObservation)
        x, y = plan.root.x
        assert (x, y) == tuple(forest.cand_x[best])
        # the best plan that must look beats the feasible plan (go to the entry, look)
        assert plan.cost < forest.f_root


class TestTheAnytimePlannerOnAMap:
    def test_forced_to_look_it_refines_to_a_plan_that_beats_the_feasible_one(self) -> None:
        reports, episode = exhausted_on("office", detour_now=False)
        assert reports[-1].exhausted
        assert len(reports) > 2  # it refined over several cycles
        costs = [r.c_fp_star for r in reports]
        assert all(b <= a + 1e-9 for a, b in itertools.pairwise(costs))
        last = reports[-1]
        assert not last.fp_star_hallway
        first = last.fp_star_first
        assert isinstance(first, tuple)
        assert first != start_of("office")
        plan = episode.incumbent()
        assert isinstance(plan.root, PlanObservation)
        assert plan.root.x == first
        assert episode.forest is not None
        assert plan.cost == last.c_fp_star < episode.forest.f_root

    def test_with_the_hallway_allowed_it_takes_it_when_no_look_pays(self) -> None:
        # The office's camera is the default one (a = 0.01): looks barely pay, and the
        # hallway at once is cheaper than the best plan that looks (measured: 43.07 s
        # against 46.99 s).
        last = exhausted_on("office", detour_now=True)[0][-1]
        assert last.fp_star_hallway
        hallway = float(built("office").detour_cost(start_of("office"))[0])
        assert last.c_fp_star == hallway
        looked = exhausted_on("office", detour_now=False)[0][-1]
        assert hallway < looked.c_fp_star
