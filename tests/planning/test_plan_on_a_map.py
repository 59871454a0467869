"""The one plan forest plans on a 2-D map through the world's candidate tables.

The forest and its kernel know a world only through :class:`CandidateTables` (the seam of
docs/model.md, section 8: "the structure of the algorithm could be used unchanged"). The
corridor drawn in 2-D is the check that the tables mean what the corridor's do: its forest is
the 1-D forest to the bit, expansion after expansion, with the hallway allowed or not.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np
import pytest
import yaml

from pacexec._model.candidates import CandidateSpace
from pacexec._model.map2d import Map2D, load_map2d
from pacexec._model.map2d.candidates import MapSpace, map_space
from pacexec._model.world import Belief, World
from pacexec._planning.plans.forest import PlanForest, PlanObservation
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

    def as_point(self, value: object) -> XY | None:
        if not isinstance(value, tuple) or len(value) != 2:
            return None
        return (float(value[0]), float(value[1]))


def forest_on(name: str, *, detour_now: bool, n_grid: int = 21) -> PlanForest[XY]:
    world2d = built(name)
    spec = world2d.spec
    world = OnTheMap(
        map_space(world2d),
        detour_now,
        v_max=spec.v_max,
        t_obs=spec.t_obs,
        robot_width=spec.robot_width,
        k=spec.k,
    )
    start = (float(world2d.start[0]), float(world2d.start[1]))
    return PlanForest(
        world,  # type: ignore[arg-type]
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
