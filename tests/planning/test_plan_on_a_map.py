"""The one plan forest plans on a 2-D map through the world's candidate tables.

The forest and its kernel know a world only through :class:`CandidateTables` (the seam of
docs/model.md, section 8: "the structure of the algorithm could be used unchanged"). The
corridor drawn in 2-D is the check that the tables mean what the corridor's do: its forest is
the 1-D forest to the bit, expansion after expansion, with the hallway allowed or not.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import cast

import numpy as np
import pytest
import yaml

from pacexec._model.candidates import CandidateSpace, PlanningWorld
from pacexec._model.map2d import Map2D, load_map2d
from pacexec._model.map2d.candidates import MapSpace, map_space
from pacexec._model.world import Belief, World
from pacexec._planning.planner import AnytimeEpisode, AnytimePlanner, run_to_exhaustion
from pacexec._planning.plans.forest import PlanForest, PlanObservation
from pacexec._planning.report import CycleReport
from pacexec._planning.settings import PlannerSettings

MAPS = Path(__file__).resolve().parents[2] / "scenarios" / "maps"
XY = tuple[float, float]


@cache
def built(name: str) -> Map2D:
    document = yaml.safe_load((MAPS / f"{name}.yaml").read_text(encoding="utf-8"))
    return load_map2d(document["world2d"])


@dataclass(frozen=True)
class OnTheMap:
    """Just what the forest asks of a world (``PlanningWorld``), over a map's candidates."""

    space: MapSpace
    detour_now: bool
    v_max: float = 0.5
    t_obs: float = 2.0
    robot_width: float = 0.7
    k: float = 2.0

    def candidate_space(self, count: int) -> CandidateSpace[XY]:
        return self.space

    def distance(self, a: XY, b: XY) -> float:
        return self.space.map.distance(a, b)

    def as_point(self, value: object) -> XY | None:
        if not isinstance(value, tuple) or len(value) != 2:
            return None
        return (float(value[0]), float(value[1]))


def on_the_map(name: str, *, detour_now: bool) -> OnTheMap:
    world2d = built(name)
    spec = world2d.spec
    return OnTheMap(
        map_space(world2d),
        detour_now,
        v_max=spec.v_max,
        t_obs=spec.t_obs,
        robot_width=spec.robot_width,
        k=spec.k,
    )


def start_of(name: str) -> XY:
    x, y = built(name).start
    return (float(x), float(y))


def forest_on(name: str, *, detour_now: bool, n_grid: int = 21) -> PlanForest[XY]:
    world2d = built(name)
    world = on_the_map(name, detour_now=detour_now)
    start = start_of(name)
    return PlanForest(
        cast("PlanningWorld[XY]", world),
        start,
        Belief(*world2d.prior(0)),
        settings=PlannerSettings(n_grid=n_grid),
    )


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


def planner_on(name: str, *, detour_now: bool) -> AnytimePlanner[XY]:
    world = cast("PlanningWorld[XY]", on_the_map(name, detour_now=detour_now))
    return AnytimePlanner(world, settings=PlannerSettings(timing="none"))


def exhausted_on(
    name: str, *, detour_now: bool
) -> tuple[list[CycleReport[XY]], AnytimeEpisode[XY]]:
    prior = Belief(*built(name).prior(0))
    return run_to_exhaustion(planner_on(name, detour_now=detour_now), start_of(name), prior)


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
