"""The planner's settings (model page §1, "Planner settings"): grid, bins, tau, timing."""

from __future__ import annotations

import pytest
from pydantic import ValidationError

from pacexec._model import World
from pacexec._planning import TIMINGS, PlannerSettings


class TestDefaults:
    def test_defaults_are_the_model_pages(self) -> None:
        s = PlannerSettings()
        assert (s.n_grid, s.n_bins, s.tau) == (21, 8, 0.05)
        assert (s.timing, s.factor, s.min_reach, s.data) == ("modelled", 1.0, 1e-6, None)

    def test_the_timings_are_the_three_modes(self) -> None:
        assert TIMINGS == ("modelled", "measured", "none")


class TestGrid:
    def test_grid_spans_x0_to_x_star_inclusive(self) -> None:
        grid = PlannerSettings(n_grid=5).grid(World())
        assert grid.tolist() == [0.0, 2.5, 5.0, 7.5, 10.0]

    def test_the_grid_follows_the_worlds_corridor(self) -> None:
        grid = PlannerSettings(n_grid=3).grid(World(x0=2.0, x_star=6.0, x_gate=6.5))
        assert grid.tolist() == [2.0, 4.0, 6.0]

    def test_a_grid_the_vision_can_use_passes_the_check(self) -> None:
        PlannerSettings().check(World())

    def test_a_grid_too_fine_for_the_vision_is_refused(self) -> None:
        world = World(vision_a=1e-8)  # 1e-6 m at x0; 1e-14 m one step of 10k points before x*
        with pytest.raises(ValueError, match="10\\^-14 m one grid step before x_star"):
            PlannerSettings(n_grid=10_001).check(world)


class TestRefused:
    @pytest.mark.parametrize(
        ("fields", "message"),
        [
            ({"n_grid": 1}, "n_grid\n  Input should be greater than or equal to 2"),
            ({"n_bins": 0}, "n_bins\n  Input should be greater than or equal to 1"),
            ({"tau": -1.0}, "tau\n  Input should be greater than or equal to 0"),
            ({"timing": "sometimes"}, "timing\n  Input should be 'modelled', 'measured' or"),
            ({"factor": 0.0}, "factor\n  Input should be greater than 0"),
            ({"min_reach": 1.0}, "min_reach\n  Input should be less than 1"),
            ({"grid": 21}, "grid\n  Extra inputs are not permitted"),
            (
                {"tau": 1e8},
                "the first planning cycle would take tau x n_bins x n_grid = 1.68e\\+10 s; "
                "expected at most 1e\\+09 s",
            ),
        ],
    )
    def test_bad_settings_are_refused(self, fields: dict[str, object], message: str) -> None:
        with pytest.raises(ValidationError, match=message):
            PlannerSettings.model_validate(fields)

    def test_settings_are_frozen(self) -> None:
        with pytest.raises(ValidationError, match="frozen"):
            PlannerSettings().tau = 1.0  # type: ignore[misc]
