"""Learning the improvement predictor on a family of 2-D maps (``pacexec learn SCENARIO``)."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

from pacexec._edges.cli import main
from pacexec._edges.scenario import load_scenario
from pacexec._errors import ScenarioError
from pacexec._planning import DataSet, KnnPredictor
from pacexec._planning.learning.family2d import (
    REFERENCE_TIME_UNIT,
    MapFamily,
    draw_map,
    map_world_of,
)
from pacexec._planning.learning.learn import collect, learn, solve_scenario
from pacexec._planning.plans.forest import PlanForest
from tests.support import one_core_each

MAPS = Path(__file__).resolve().parents[2] / "scenarios" / "maps"


def section(name: str) -> dict[str, object]:
    data: dict[str, object] = yaml.safe_load((MAPS / f"{name}.yaml").read_text("utf-8"))["world2d"]
    return data


#: Two coarse maps of the corner (a few hundred nodes, well under a second each).
TINY = MapFamily.of(
    [section("corner")], n_maps=2, spacing=(1.0,), nodes_per_scenario=200, nodes_per_set=150
)


class TestFamily:
    def test_the_maps_are_drawn_from_the_seed_alone(self) -> None:
        again = MapFamily.of([section("corner")], n_maps=2, spacing=(1.0,))
        other = replace(TINY, seed=TINY.seed + 1)
        assert [s.section for s in TINY.scenarios()] == [s.section for s in again.scenarios()]
        assert TINY.scenarios()[0].section != other.scenarios()[0].section

    def test_a_generator_passed_down_draws_the_map(self) -> None:
        a = draw_map(TINY, 0, np.random.default_rng(5))
        b = draw_map(TINY, 0, np.random.default_rng(5))
        assert a == b

    def test_variations_stay_within_the_familys_ranges(self) -> None:
        family = MapFamily.of([section("office"), section("corner")], n_maps=6)
        base = [json.loads(b) for b in family.bases]
        for scenario in family.scenarios():
            drawn = json.loads(scenario.section)
            gate, old = drawn["gates"][0], base[scenario.base]["gates"][0]
            assert 0.05 <= gate["p_passable"] <= 0.95
            assert 0.05 <= gate["sigma0"] <= 0.3
            assert 0.005 <= drawn["vision"]["a"] <= 0.02
            assert scenario.spacing in family.spacing
            for key in ("start", "goal"):
                assert np.max(np.abs(np.subtract(drawn[key], base[scenario.base][key]))) <= 1.5
            moved = np.subtract(gate["jambs"], old["jambs"])
            assert np.allclose(moved[0], moved[1])  # the jambs move together
            assert np.hypot(*moved[0]) <= 0.2 + 1e-12
        assert [s.base for s in family.scenarios()] == [0, 1, 0, 1, 0, 1]

    def test_a_narrow_corridor_gets_maps_too(self) -> None:
        family = MapFamily.of([section("corridor2d")], n_maps=4, spacing=(1.0,))
        assert len(family.scenarios()) == 4

    def test_every_drawn_map_passes_the_map_checks(self) -> None:
        for scenario in TINY.scenarios():
            world, origin, scale = scenario.build()
            assert world.start_point() == origin
            assert scale == pytest.approx(world.candidate_space(21).time_unit / REFERENCE_TIME_UNIT)

    def test_a_base_map_with_two_gates_is_refused(self) -> None:
        with pytest.raises(ScenarioError, match=r"world2d\.gates"):
            MapFamily.of([section("two_gates")])

    def test_a_bad_base_map_is_refused_naming_the_field(self) -> None:
        bad = {**section("corner"), "start": [4.0, 5.0]}  # inside the block
        with pytest.raises(ScenarioError, match=r"world2d\.start"):
            map_world_of(bad, 0.5)
        with pytest.raises(ScenarioError, match=r"world2d\.colour"):
            map_world_of({**section("corner"), "colour": 1}, 0.5)

    def test_bad_ranges_are_refused(self) -> None:
        with pytest.raises(ValueError, match="n_maps must be at least 1"):
            replace(TINY, n_maps=0)
        with pytest.raises(ValueError, match="p_passable must lie below 1"):
            replace(TINY, p_passable=(0.5, 1.0))

    def test_the_header_records_the_family(self) -> None:
        d = json.loads(json.dumps(TINY.to_dict()))
        assert d["world"] == "map2d"
        assert d["bases"] == [section("corner")]
        assert d["n_maps"] == 2
        assert d["time_unit"] == REFERENCE_TIME_UNIT == 20.0
        assert "n_grid" not in d


class TestLearnOnMaps:
    def test_a_maps_nodes_are_recorded_in_the_corridors_time_unit(self) -> None:
        scenario = TINY.scenarios()[0]
        world, origin, scale = scenario.build()
        plain = solve_scenario(world, origin, TINY, 0)
        scaled = solve_scenario(world, origin, TINY, 0, time_scale=scale)
        assert scale != 1.0
        assert np.allclose(scaled.dc_ub * scale, plain.dc_ub)
        assert np.allclose(scaled.improvement * scale, plain.improvement)
        assert scaled.sigma2.tolist() == plain.sigma2.tolist()

    def test_a_data_set_learned_on_maps_drives_the_forest_on_a_map(self, tmp_path: Path) -> None:
        data = learn(TINY, workers=1)
        path = tmp_path / "maps.npz"
        data.save(path)
        back = DataSet.load(path, expected=TINY.to_dict())
        assert len(back) > 100
        assert np.all(back.improvement >= 0.0)
        world, origin, _ = TINY.scenarios()[1].build()
        forest = PlanForest(world, origin, world.prior, predictor=KnnPredictor(back))
        forest.expand()
        assert np.all(np.isfinite(forest.c_temp))
        assert np.all(forest.predicted_improvement() >= 0.0)

    @one_core_each
    def test_the_nodes_do_not_depend_on_the_number_of_workers(self) -> None:
        one = collect(TINY, workers=1)
        two = collect(TINY, workers=2)
        for a, b in zip(one, two, strict=True):
            assert a.improvement.tolist() == b.improvement.tolist()


def cli(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str]:
    status = main(list(argv))
    return status, capsys.readouterr().err


def corner_scenario(tmp_path: Path, extra: str = "") -> Path:
    path = tmp_path / "corner.yaml"
    path.write_text((MAPS / "corner.yaml").read_text("utf-8") + extra, encoding="utf-8")
    return path


class TestLearnCommand:
    def test_learn_on_a_maps_family_writes_a_data_set(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        out = tmp_path / "maps.npz"
        scenario = corner_scenario(tmp_path, "planner: {spacing: 1.0}\n")
        status, err = cli(
            capsys, "learn", "--out", str(out), str(scenario), "--maps", "1", "--quick"
        )
        assert status == 0, err
        assert "learn: solving 1 scenarios" in err
        params = DataSet.load(out).params
        assert (params["world"], params["n_maps"], params["seed"]) == ("map2d", 1, 2026)

    def test_a_learned_map_data_set_is_a_maps_planner_data(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        data = tmp_path / "maps.npz"
        learn(TINY, workers=1).save(data)
        scenario = corner_scenario(tmp_path, f"planner: {{data: '{data}', spacing: 1.0}}\n")
        assert load_scenario(scenario).planner.data == str(data)
        status, err = cli(capsys, str(scenario), "--seed", "1")
        assert status == 0, err
        corridor = tmp_path / "corridor.yaml"
        corridor.write_text(f"planner: {{data: '{data}'}}\n", encoding="utf-8")
        status, err = cli(capsys, str(corridor))
        assert status == 2
        assert f"planner.data: {data} was learned on 2-D maps" in err

    @pytest.mark.parametrize(
        ("args", "problem"),
        [
            (["--maps", "3"], "--maps: only with world2d: SCENARIO files"),
            (["--seed", "3"], "--seed: only with world2d: SCENARIO files"),
            (["{corner}", "--maps", "0"], "--maps: must be at least 1, got 0"),
            (["{corridor}"], "{corridor}: world2d: a corridor scenario"),
            (["{two_gates}"], "{two_gates}: world2d.gates: a mission plans for one gate"),
            (["{corner}", "{bins}"], "{bins}: planner: n_bins=4, min_reach=1e-06, but"),
        ],
    )
    def test_bad_input_is_one_line_and_exit_status_two(
        self,
        capsys: pytest.CaptureFixture[str],
        tmp_path: Path,
        args: list[str],
        problem: str,
    ) -> None:
        corridor = tmp_path / "corridor.yaml"
        corridor.write_text("seed: 1\n", encoding="utf-8")
        bins = tmp_path / "bins.yaml"
        bins.write_text((MAPS / "office.yaml").read_text("utf-8") + "planner: {n_bins: 4}\n")
        names = {
            "corner": str(MAPS / "corner.yaml"),
            "corridor": str(corridor),
            "two_gates": str(MAPS / "two_gates.yaml"),
            "bins": str(bins),
        }
        out = tmp_path / "out.npz"
        status, err = cli(capsys, "learn", "--out", str(out), *(a.format(**names) for a in args))
        assert status == 2
        assert err.startswith("pacexec: error: ")
        assert problem.format(**names) in err
        assert err.count("\n") == 1
        assert "Traceback" not in err
        assert not out.exists()

    def test_the_out_file_is_never_a_scenario(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        scenario = corner_scenario(tmp_path)
        before = scenario.read_text("utf-8")
        for out in (scenario, tmp_path / "corner.npz.yaml"):
            status, err = cli(capsys, "learn", "--out", str(out), str(scenario), "--quick")
            assert status == 2
            assert "--out: " in err
        assert scenario.read_text("utf-8") == before
