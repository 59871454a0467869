"""Scenarios on a 2-D map: a ``world2d:`` section instead of ``world:``, run from the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from pacexec._edges.cli import main
from pacexec._edges.mission import Mission
from pacexec._edges.scenario import load_scenario, parse_scenario
from pacexec._errors import ScenarioError
from pacexec._model.map2d import MapWorld
from pacexec._robot import MapRobot

MAPS = Path(__file__).resolve().parents[2] / "scenarios" / "maps"
OFFICE = MAPS / "office.yaml"


def office_with(**world2d: object) -> str:
    """The office map as a scenario document, with ``world2d`` fields replaced or added."""
    document = yaml.safe_load(OFFICE.read_text(encoding="utf-8"))
    document["world2d"].update(world2d)
    return yaml.safe_dump(document)


def cli(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    status = main(list(argv))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


class TestAMapScenario:
    def test_it_makes_a_mission_on_the_map_with_the_maps_robot(self) -> None:
        scenario = load_scenario(OFFICE)
        assert isinstance(scenario.map_world, MapWorld)
        assert scenario.prior == scenario.map_world.prior
        mission = Mission(scenario, strategy="parallel", true_width=0.95)
        assert isinstance(mission.robot, MapRobot)
        assert mission.world is scenario.map_world

    def test_detour_now_is_the_worlds_and_false_makes_the_robot_look(
        self, tmp_path: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        path = tmp_path / "office.yaml"
        path.write_text(office_with(detour_now=False), encoding="utf-8")
        status, out, _ = cli(capsys, str(path), "--json", "--true-width", "0.95", "--seed", "1")
        assert status == 0
        summary = json.loads(out)
        assert summary["route"] == "gate"
        assert summary["observations"]
        assert summary["position"] == [14.5, 4.5]

    def test_with_the_hallway_allowed_the_office_robot_takes_it_unseen(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        status, out, _ = cli(capsys, str(OFFICE), "--strategy", "hiding")
        assert status == 0
        assert "the hallway taken without looking" in out
        assert "robot at (14.50, 4.50) m" in out

    def test_the_verbose_log_shows_the_robots_point_on_the_map(
        self, tmp_path: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        path = tmp_path / "office.yaml"
        path.write_text(office_with(detour_now=False), encoding="utf-8")
        status, _, err = cli(capsys, str(path), "-v", "--true-width", "0.95")
        assert status == 0
        assert "( 1.50,  4.50)  cycle 0:" in err

    def test_plot_draws_the_missions_on_the_map(
        self, tmp_path: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        pytest.importorskip("matplotlib")
        chart = tmp_path / "office.png"
        status, _, err = cli(capsys, str(OFFICE), "--plot", str(chart))
        assert status == 0
        assert chart.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert "wrote the chart" in err


class TestTheOptimumOfAMap:
    @pytest.mark.slow
    def test_pacexec_optimal_solves_the_maps_reference_not_the_corridors(
        self, tmp_path: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        document = yaml.safe_load(OFFICE.read_text(encoding="utf-8"))
        document["planner"] = {"spacing": 1.0}  # 36 looks: a few seconds
        path = tmp_path / "office.yaml"
        path.write_text(yaml.safe_dump(document), encoding="utf-8")
        status, out, _ = cli(capsys, "optimal", str(path))
        assert status == 0
        summary = json.loads(out)
        world = load_scenario(path).map_world
        assert world is not None
        hallway = float(world.map2d.detour_cost(world.start_point())[0])
        assert summary["hallway_cost"] == hallway  # the map's hallway, not the corridor's 60 s
        assert summary["optimal_cost"] == min(summary["hallway_cost"], summary["looking_cost"])
        assert summary["forced_look_cost"] >= summary["looking_cost"]
        assert summary["n_looks"] == 36


class TestBadMapScenarios:
    def test_a_corridor_world_and_a_map_together_are_refused(self) -> None:
        text = office_with() + "world:\n  x0: 1.0\n"
        with pytest.raises(ScenarioError, match=r"give world .* or world2d .*, not both"):
            parse_scenario(text, source="both.yaml")

    def test_a_bad_map_field_is_named_with_the_file(self) -> None:
        text = office_with(start=[8.0, 4.5])  # inside the desks' row
        with pytest.raises(ScenarioError) as caught:
            parse_scenario(text, source="bad.yaml")
        assert caught.value.field.startswith("world2d.start")
        assert caught.value.source == "bad.yaml"

    def test_an_unknown_key_is_named_with_every_key_the_section_takes(self) -> None:
        with pytest.raises(ScenarioError) as caught:
            parse_scenario(office_with(robot_widht=0.7), source="x.yaml")
        assert caught.value.field == "world2d.robot_widht"
        assert "detour_now" in caught.value.problem
        assert "robot_width" in caught.value.problem

    def test_detour_now_must_be_a_boolean(self) -> None:
        with pytest.raises(ScenarioError, match=r"world2d\.detour_now"):
            parse_scenario(office_with(detour_now=1), source="x.yaml")

    def test_a_map_of_two_gates_says_one_gate_is_planned_at_a_time(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        status, _, err = cli(capsys, str(MAPS / "two_gates.yaml"))
        assert status == 2
        assert "world2d.gates" in err
        assert "one gate" in err
        assert "Traceback" not in err
