"""A strategy and a planner that cannot work together are an error naming both; one default."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pacexec import AnytimePlanner, SimulatedRobot, SlicedPlanner, World
from pacexec._edges.scenario import Scenario
from pacexec._executive import DEFAULT_STRATEGY, Executive
from pacexec._planning.scripted import ScriptedPlanner

WORLD = World()


def robot() -> SimulatedRobot:
    return SimulatedRobot(WORLD, true_width=0.9, rng=np.random.default_rng(0))


class TestPairing:
    def test_a_slicing_strategy_with_a_planner_of_whole_cycles_names_both(self) -> None:
        with pytest.raises(ValueError, match=r"strategy 'hiding' slices .* got AnytimePlanner"):
            Executive(WORLD, robot(), AnytimePlanner(WORLD), "hiding")

    def test_a_strategy_of_whole_cycles_with_a_sliced_planner_names_both(self) -> None:
        with pytest.raises(ValueError, match="'parallel' reads whole cycles, but SlicedPlanner"):
            Executive(WORLD, robot(), SlicedPlanner(WORLD), "parallel")

    def test_a_preparing_strategy_needs_a_planner_that_prepares(self) -> None:
        with pytest.raises(ValueError, match=r"'hiding' prepares .* got ScriptedPlanner"):
            Executive(WORLD, robot(), ScriptedPlanner([], reports_slices=True), "hiding")

    def test_the_pairs_that_work_are_accepted(self) -> None:
        Executive(WORLD, robot(), AnytimePlanner(WORLD), "parallel")
        Executive(WORLD, robot(), SlicedPlanner(WORLD), "hiding")
        Executive(WORLD, robot(), SlicedPlanner(WORLD), "sliced")


class TestOneDefault:
    def test_the_executive_the_scenario_and_the_cli_default_to_hiding(self) -> None:
        executive = Executive(WORLD, robot(), SlicedPlanner(WORLD))

        assert DEFAULT_STRATEGY == "hiding"
        assert executive.strategy.name == DEFAULT_STRATEGY
        assert Scenario().strategy == DEFAULT_STRATEGY


class TestArguments:
    @pytest.mark.parametrize("timeout", [0.0, -1.0, math.nan, math.inf])
    def test_a_call_timeout_must_be_positive_and_finite(self, timeout: float) -> None:
        with pytest.raises(ValueError, match="call_timeout must be positive and finite"):
            Executive(WORLD, robot(), AnytimePlanner(WORLD), "parallel", call_timeout=timeout)

    @pytest.mark.parametrize("episodes", [0, -3])
    def test_max_episodes_must_be_at_least_one(self, episodes: int) -> None:
        with pytest.raises(ValueError, match="max_episodes must be at least 1"):
            Executive(WORLD, robot(), AnytimePlanner(WORLD), "parallel", max_episodes=episodes)

    def test_a_planner_built_for_another_world_is_refused(self) -> None:
        other = AnytimePlanner(World(x_star=8.0, x_gate=8.5))

        with pytest.raises(ValueError, match="built for another world"):
            Executive(WORLD, robot(), other, "parallel")
