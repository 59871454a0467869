"""Scenario files: YAML validated by pydantic; every error names its field."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pacexec._edges.scenario import Scenario, load_scenario, parse_scenario, scenario_schema
from pacexec._errors import ScenarioError
from pacexec._model import World
from pacexec._planning import PlannerSettings


def error_of(text: str) -> ScenarioError:
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text, source="s.yaml")
    return info.value


class TestParsing:
    """Documents become Scenarios with the model page's defaults."""

    def test_an_empty_mapping_is_the_default_scenario(self) -> None:
        scenario = parse_scenario("{}")

        assert scenario == Scenario()
        assert scenario.world == World()
        assert (scenario.seed, scenario.true_width, scenario.strategy) == (0, None, "hiding")
        assert (scenario.clock, scenario.planner.timing) == ("virtual", "modelled")
        planner = scenario.planner
        assert planner == PlannerSettings()
        assert (planner.n_grid, planner.n_bins, planner.tau) == (21, 8, 0.05)

    def test_values_are_read_with_their_units(self) -> None:
        scenario = parse_scenario(
            "world:\n  v_max: 0.25\n  p_passable: 0.1\n"
            "true_width: 0.75\nseed: 12\nplanner: {timing: none, tau: 1.0e-3}\n"
        )

        assert (scenario.world.v_max, scenario.world.p_passable) == (0.25, 0.1)
        assert (scenario.planner.tau, scenario.true_width, scenario.seed) == (0.001, 0.75, 12)
        assert scenario.planner.timing == "none"

    def test_a_yaml_1_1_exponent_without_a_dot_is_still_a_number(self) -> None:
        assert parse_scenario("planner: {tau: 1e-4}").planner.tau == 1e-4


class TestErrors:
    """One ScenarioError naming the dotted field and the problem; no pydantic noise."""

    def test_an_unknown_top_level_key_is_rejected_with_the_known_ones(self) -> None:
        error = error_of("wrold: {}")

        assert error.field == "wrold"
        assert error.problem.startswith("unknown key; expected one of description, world,")
        assert str(error).startswith("s.yaml: wrold: unknown key")

    def test_an_unknown_key_of_the_world_names_its_path(self) -> None:
        error = error_of("world:\n  speed: 2\n")

        assert (error.field, error.problem.split(";")[0]) == ("world.speed", "unknown key")
        assert "v_max" in error.problem

    @pytest.mark.parametrize("name", ["n_grid", "n_bins", "tau"])
    def test_a_planner_setting_in_the_world_says_where_it_went(self, name: str) -> None:
        error = error_of(f"world: {{{name}: 4}}")

        assert (error.field, error.problem) == (
            "world",
            f"{name} is a planner setting now: give it as planner.{name} in a scenario, or "
            f"PlannerSettings({name}=...) in Python",
        )

    def test_a_bad_value_names_the_field_the_rule_and_what_came(self) -> None:
        error = error_of("world: {v_max: -1}")

        assert str(error) == "s.yaml: world.v_max: Input should be greater than 0, got -1"

    def test_irsims_robot_on_the_corridor_names_the_robot_field(self) -> None:
        error = error_of("robot: irsim")

        assert error.field == "robot"
        assert "drives a map only" in error.problem
        assert parse_scenario("{}").robot == "ideal"

    def test_an_unknown_consistency_criterion_names_the_field_and_the_choices(self) -> None:
        error = error_of("consistency: greedy")

        assert error.field == "consistency"
        assert "'strict', 'expected-gain', 'clusters' or 'stand'" in error.problem
        assert parse_scenario("{}").consistency is None  # each strategy's own
        assert parse_scenario("consistency: clusters").consistency == "clusters"

    def test_a_wrong_type_names_the_field(self) -> None:
        error = error_of("seed: many")

        assert error.field == "seed"
        assert "valid integer" in error.problem

    def test_an_inconsistent_world_names_the_world(self) -> None:
        error = error_of("world: {x0: 12.0}")

        assert (error.field, error.problem) == (
            "world",
            "x0 must lie before x_star; got x0=12.0, x_star=10.0",
        )

    def test_mu0_and_p_passable_together_are_rejected(self) -> None:
        assert error_of("world: {mu0: 0.8, p_passable: 0.5}").problem == (
            "give mu0 or p_passable, not both"
        )

    def test_several_problems_are_counted(self) -> None:
        error = error_of("world: {v_max: -1, t_obs: -2}\nseed: -3\n")

        assert error.problem.endswith("(and 2 more problems)")

    def test_a_yaml_syntax_error_says_the_line(self) -> None:
        error = error_of("planner:\n  n_bins: 4\n   tau: [1\n")

        assert error.field == ""
        assert str(error).startswith("s.yaml: line 3, column")

    def test_a_duplicate_key_is_an_error(self) -> None:
        error = error_of("seed: 1\nseed: 2\n")

        assert str(error) == "s.yaml: line 2, column 1: duplicate key 'seed'"

    @pytest.mark.parametrize("text", ["", "   \n", "# only a comment\n"])
    def test_an_empty_document_says_so(self, text: str) -> None:
        assert error_of(text).problem.startswith("the document is empty")

    def test_a_document_that_is_not_a_mapping_says_what_it_is(self) -> None:
        assert error_of("- 1\n- 2\n").problem == "expected a mapping at the top level, got list"

    def test_a_missing_file_says_so(self, tmp_path: Path) -> None:
        with pytest.raises(ScenarioError, match=r"nope\.yaml: no such file$"):
            load_scenario(tmp_path / "nope.yaml")

    def test_a_directory_is_not_a_scenario(self, tmp_path: Path) -> None:
        with pytest.raises(ScenarioError, match="is a directory"):
            load_scenario(tmp_path)

    def test_every_message_is_one_line(self) -> None:
        for text in ["wrold: 1", "world: {v_max: x}", "a: [", "", "seed: 1\nseed: 1"]:
            assert "\n" not in str(error_of(text))


class TestDerived:
    """Overrides, the prior, and the mission's random numbers."""

    def test_overrides_are_validated_again(self) -> None:
        with pytest.raises(ScenarioError, match=r"^true_width: Input should be greater than 0"):
            Scenario().with_overrides(true_width=-1.0)

    def test_none_leaves_a_value_as_it_is(self) -> None:
        assert Scenario(seed=4).with_overrides(seed=None).seed == 4

    def test_with_p_passable_replaces_mu0(self) -> None:
        scenario = parse_scenario("world: {mu0: 0.9}").with_p_passable(0.25)

        assert (scenario.world.mu0, scenario.world.p_passable) == (None, 0.25)

    def test_a_given_width_is_used_as_it_is(self) -> None:
        width, sampled, _noise = Scenario(true_width=0.65).random_streams()

        assert (width, sampled) == (0.65, False)

    def test_a_missing_width_is_sampled_from_the_prior_with_the_seed(self) -> None:
        widths = [Scenario(seed=s).random_streams()[0] for s in range(400)]

        assert Scenario(seed=1).random_streams()[:2] == (widths[1], True)
        prior = World().prior
        assert abs(np.mean(widths) - prior.mu) < 4 * prior.sigma / np.sqrt(400)

    def test_giving_the_width_does_not_change_the_noise_of_a_seed(self) -> None:
        a = Scenario(seed=9).random_streams()[2].standard_normal(3)
        b = Scenario(seed=9, true_width=0.8).random_streams()[2].standard_normal(3)

        assert a.tolist() == b.tolist()


class TestSchema:
    """The JSON Schema of scenario files."""

    def test_it_describes_every_section_and_forbids_unknown_keys(self) -> None:
        schema = scenario_schema()

        assert set(schema["properties"]) == {
            "description",
            "world",
            "world2d",
            "true_width",
            "seed",
            "strategy",
            "clock",
            "robot",
            "consistency",
            "planner",
            "executive",
            "faults",
        }
        assert schema["additionalProperties"] is False
        world = schema["$defs"]["World"]
        assert world["additionalProperties"] is False
        assert world["properties"]["v_max"]["description"] == "top speed of the robot [m/s]"
        assert not {"n_grid", "n_bins", "tau"} & set(world["properties"])
        planner = schema["$defs"]["PlannerSettings"]
        assert planner["additionalProperties"] is False
        assert {"n_grid", "n_bins", "tau", "timing"} <= set(planner["properties"])
