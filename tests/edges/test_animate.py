"""The map chart's layers, the mission at any moment, and ``--animate``'s GIF."""

from __future__ import annotations

import functools
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image, ImageSequence

from pacexec import load_scenario, run
from pacexec._edges.animate_map import animate_map_missions
from pacexec._edges.cli import main
from pacexec._edges.map_state import frame_times, legs, moment
from pacexec._edges.mission import Mission
from pacexec._edges.plot_map import OUTCOME_MARK, cycle_zero_c_new, map_figure
from pacexec._edges.scenario import Scenario
from pacexec._executive import MissionResult

ROOT = Path(__file__).resolve().parents[2]
OFFICE = ROOT / "scenarios" / "maps" / "office.yaml"
OFFICE_LOOK = ROOT / "benchmarks" / "scenarios" / "office_look.yaml"
XY = tuple[float, float]


@functools.cache
def office_look() -> tuple[Scenario, MissionResult[XY]]:
    scenario = load_scenario(OFFICE_LOOK)
    return scenario, run(Mission(scenario, strategy="hiding", seed=0).run())


class TestTheMissionAtAMoment:
    def test_the_robot_starts_at_the_start_and_ends_where_the_mission_ended(self) -> None:
        scenario, result = office_look()
        world = scenario.map_world
        assert world is not None
        route = legs(result, world)
        first = moment(result, world, 0.0, route)
        assert first.position == world.start_point()
        assert first.record is None
        assert first.looks == ()
        assert not first.ended
        last = moment(result, world, result.mission_time, route)
        assert last.ended
        assert math.dist(last.position, result.position) < 1e-9
        assert len(last.looks) == len(result.observations) >= 1

    def test_between_waypoints_it_has_driven_v_max_times_the_time_along_the_path(self) -> None:
        scenario, result = office_look()
        world = scenario.map_world
        assert world is not None
        route = legs(result, world)
        leg = next(leg for leg in route if leg.length > 1.0)
        dt = 0.5 * leg.length / world.v_max
        before = moment(result, world, leg.start, route)
        now = moment(result, world, leg.start + dt, route)
        assert length(now.travelled) - length(before.travelled) == pytest.approx(
            world.v_max * dt, rel=1e-9
        )
        assert now.position == pytest.approx(tuple(now.travelled[-1]), abs=1e-12)

    def test_the_belief_after_a_look_is_what_colours_the_gate(self) -> None:
        scenario, result = office_look()
        world = scenario.map_world
        assert world is not None
        look = result.observations[0]
        before = moment(result, world, look.time - 1e-6, legs(result, world))
        after = moment(result, world, look.time, legs(result, world))
        p_prior = before.p_passable
        assert after.p_passable != p_prior
        # a look that says "passable" leaves the belief almost sure of it
        if look.classification == "passable":
            assert after.p_passable > 0.95


def length(polyline: np.ndarray[Any, Any]) -> float:
    return float(np.sum(np.hypot(*np.diff(polyline, axis=0).T)))


class TestFrameTimes:
    def test_a_frame_at_every_report_look_and_end(self) -> None:
        _, result = office_look()
        times = frame_times([result], 1_000)
        for record in result.cycle_log:
            assert record.time in times
        for look in result.observations:
            assert look.time in times
        assert times[0] == 0.0
        assert times[-1] == result.path[-1][0]
        assert times == sorted(set(times))

    def test_thinning_keeps_the_first_and_the_last(self) -> None:
        _, result = office_look()
        everything = frame_times([result], 1_000)
        thinned = frame_times([result], 4)
        assert len(thinned) == 4 < len(everything)
        assert thinned[0] == everything[0]
        assert thinned[-1] == everything[-1]


class TestTheChart:
    def test_candidates_are_coloured_by_their_cycle_zero_c_new(self) -> None:
        scenario, _ = office_look()
        c_new = cycle_zero_c_new(scenario)
        assert scenario.map_world is not None
        lattice = {tuple(map(float, p)) for p in scenario.map_world.map2d.candidates}
        assert set(c_new) <= lattice | {scenario.map_world.exact_point()}
        assert all(math.isfinite(v) and v > 0.0 for v in c_new.values())
        assert len(set(c_new.values())) > 1  # a colour scale, not one colour

    def test_each_look_is_marked_with_its_outcome(self) -> None:
        scenario, result = office_look()
        assert scenario.map_world is not None
        figure = map_figure([result], scenario.map_world, c_new=cycle_zero_c_new(scenario))
        texts = [t.get_text() for t in figure.axes[0].texts]
        for look in result.observations:
            assert OUTCOME_MARK[look.classification] in texts
        assert any(t.startswith("P(pass) ") for t in texts)

    def test_a_corridor_scenario_has_no_map_to_colour(self) -> None:
        with pytest.raises(ValueError, match="no world2d: map"):
            cycle_zero_c_new(load_scenario(ROOT / "scenarios" / "default.yaml"))


class TestTheAnimation:
    def test_a_gif_with_a_frame_per_moment_that_changes_over_the_mission(
        self, tmp_path: Path
    ) -> None:
        scenario, result = office_look()
        assert scenario.map_world is not None
        out = animate_map_missions([result], scenario.map_world, tmp_path / "m.gif",
                                   max_frames=6)  # fmt: skip
        with Image.open(out) as gif:
            assert gif.format == "GIF"
            frames = [np.asarray(f.convert("RGB")) for f in ImageSequence.Iterator(gif)]
        assert len(frames) == len(frame_times([result], 6)) == 6
        first, last = frames[0], frames[-1]
        assert np.mean(np.any(first != last, axis=2)) > 0.001
        assert not list(tmp_path.glob(".m.gif.*"))  # the temporary file is gone

    @pytest.mark.parametrize(
        ("kwargs", "message"),
        [({"frame_seconds": 0.0}, "frame_seconds"), ({"max_frames": 1}, "max_frames")],
    )
    def test_bad_arguments_are_refused(
        self, tmp_path: Path, kwargs: dict[str, Any], message: str
    ) -> None:
        scenario, result = office_look()
        assert scenario.map_world is not None
        with pytest.raises(ValueError, match=message):
            animate_map_missions([result], scenario.map_world, tmp_path / "m.gif", **kwargs)
        with pytest.raises(ValueError, match="no mission"):
            animate_map_missions([], scenario.map_world, tmp_path / "m.gif")


class TestTheCommand:
    def test_animate_writes_the_gif_and_says_so(
        self, tmp_path: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        out = tmp_path / "office.gif"
        assert main([str(OFFICE), "--animate", str(out)]) == 0
        assert "wrote the animation to" in capsys.readouterr().err
        with Image.open(out) as gif:
            assert sum(1 for _ in ImageSequence.Iterator(gif)) > 2

    @pytest.mark.parametrize(
        ("scenario", "target", "message"),
        [
            (ROOT / "scenarios" / "default.yaml", "a.gif",
             "--animate: plays a mission on a world2d: map"),
            (OFFICE, "a.png", "--animate: expected a file name ending in .gif"),
        ],
    )  # fmt: skip
    def test_mistakes_exit_2_with_one_line_before_any_mission(
        self,
        tmp_path: Path,
        capsys: pytest.CaptureFixture[str],
        scenario: Path,
        target: str,
        message: str,
    ) -> None:
        assert main([str(scenario), "--animate", str(tmp_path / target)]) == 2
        err = capsys.readouterr().err
        assert message in err
        assert "Traceback" not in err
        assert not (tmp_path / target).exists()

    def test_it_never_overwrites_the_scenario(
        self, tmp_path: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        copy = tmp_path / "office.gif"
        copy.write_text(OFFICE.read_text())  # a scenario whose name ends in .gif
        text = copy.read_text()
        assert main([str(copy), "--animate", str(copy)]) == 2
        assert "is the scenario" in capsys.readouterr().err
        assert copy.read_text() == text
