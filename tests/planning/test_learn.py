"""Specification of the learning phase that builds the improvement data set."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from pacexec._planning import DataSet, KnnPredictor, PlannerSettings
from pacexec._planning.learning.learn import (
    DEFAULT_GRID,
    QUICK_GRID,
    collect,
    learn,
    learn_main,
    solve_scenario,
)
from tests.support import one_core_each

#: An even smaller grid than QUICK_GRID, for the multi-process determinism check.
TINY = replace(QUICK_GRID, p_passable=(0.25, 0.6), nodes_per_scenario=200)


class TestGrid:
    def test_the_default_grid_is_the_product_of_its_parameters(self) -> None:
        g = DEFAULT_GRID
        expected = (
            len(g.p_passable) * len(g.sigma0) * len(g.vision_a) * len(g.geometry) * len(g.start)
        )
        assert len(g.worlds()) == expected == 792

    def test_scenario_worlds_carry_the_grids_parameters(self) -> None:
        world, origin = DEFAULT_GRID.worlds()[-1]
        assert (world.p_passable, world.sigma0, world.vision_a) == (0.95, 0.3, 0.02)
        assert (world.x_star, world.x_gate, world.l_detour) == (6.0, 6.5, 20.0)
        assert origin == 3.0

    def test_the_scenarios_are_solved_with_the_grids_planner_settings(self) -> None:
        assert DEFAULT_GRID.settings == PlannerSettings(n_grid=21, n_bins=8, min_reach=1e-6)
        coarse = replace(QUICK_GRID, n_grid=11, n_bins=4, start=(0.5,))
        assert (coarse.settings.n_grid, coarse.settings.n_bins) == (11, 4)
        world, origin = coarse.worlds()[0]
        assert origin == coarse.settings.grid(world)[5] == 5.0

    def test_the_grid_is_recorded_as_json(self) -> None:
        d = json.loads(json.dumps(DEFAULT_GRID.to_dict()))
        assert d["geometry"] == [[10.0, 30.0], [10.0, 50.0], [6.0, 20.0]]
        assert d["n_bins"] == 8
        assert d["seed"] == 1998


class TestLearn:
    def test_a_quick_data_set_saves_loads_and_predicts(self, tmp_path: Path) -> None:
        data = learn(QUICK_GRID, workers=1)
        path = tmp_path / "quick.npz"
        data.save(path)
        back = DataSet.load(path, expected=QUICK_GRID.to_dict())
        assert len(back) == len(data) > 500
        assert np.all(back.improvement >= 0.0)
        assert np.all(back.improvement <= back.dc_ub * (1 + 1e-6) + 1e-6)
        pred = KnnPredictor(back).predict(back.dc_ub[:50], back.sigma2[:50], back.p[:50])
        assert np.all((pred >= 0.0) & (pred <= back.dc_ub[:50]))

    @one_core_each
    def test_the_nodes_do_not_depend_on_the_number_of_workers(self) -> None:
        one = collect(TINY, workers=1)
        two = collect(TINY, workers=2)
        assert len(one) == len(two) == 2
        for a, b in zip(one, two, strict=True):
            assert a.improvement.tolist() == b.improvement.tolist()
            assert a.dc_ub.tolist() == b.dc_ub.tolist()

    def test_a_scenario_keeps_a_seeded_sample_of_its_nodes(self) -> None:
        world, origin = TINY.worlds()[0]
        a = solve_scenario(world, origin, TINY, 0)
        b = solve_scenario(world, origin, TINY, 0)
        c = solve_scenario(world, origin, TINY, 1)
        assert len(a) == TINY.nodes_per_scenario
        assert a.p.tolist() == b.p.tolist() != c.p.tolist()

    def test_progress_is_reported_per_scenario(self) -> None:
        seen: list[tuple[int, int]] = []
        collect(TINY, workers=1, progress=lambda done, total: seen.append((done, total)))
        assert seen == [(1, 2), (2, 2)]

    def test_zero_workers_are_refused(self) -> None:
        with pytest.raises(ValueError, match="workers must be at least 1"):
            collect(TINY, workers=0)


class TestLearnMain:
    def test_learn_main_writes_the_file_and_reports_on_stderr(
        self, tmp_path: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        out = tmp_path / "d.npz"
        assert learn_main(out, quick=True, workers=1) == 0
        err = capsys.readouterr().err
        assert "learn: solving 3 scenarios" in err
        assert "learn: 3/3 scenarios solved" in err
        assert f"nodes to {out}" in err
        assert len(DataSet.load(out, expected=QUICK_GRID.to_dict())) > 0

    def test_an_unwritable_destination_returns_one(
        self, tmp_path: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        assert learn_main(tmp_path / "no" / "such" / "dir.npz", quick=True, workers=1) == 1
        assert "cannot write" in capsys.readouterr().err
