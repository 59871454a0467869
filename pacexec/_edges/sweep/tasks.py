"""One task: the world it samples (common random numbers) and every strategy's mission on it.

This module is the sweep's only door to the missions themselves: the one import of
``run_mission_sync`` is here, lazily, so that a worker process pays for it only when it runs.
"""

from __future__ import annotations

import numpy as np

from ..scenario import Scenario
from .results import MissionRow, TaskResult
from .spec import SweepSpec, SweepTask

__all__ = ["run_task", "task_world"]


def task_world(spec: SweepSpec, task: SweepTask) -> tuple[Scenario, float, int]:
    """The scenario of the task's missions, the true width they meet and their seed.

    The mission seed is the first word of ``SeedSequence(seed, spawn_key=(sample,))``; the
    scenario is ``spec.scenario`` at the task's p with that seed and no true width, so each
    mission samples the width itself (:meth:`~pacexec.Scenario.random_streams`): the first
    standard normal ``u`` of the seed's first stream gives ``mu0(p) + sigma0 * u``, and the
    second stream gives the observation noise.
    """
    sequence = np.random.SeedSequence(spec.seed, spawn_key=(task.sample,))
    mission_seed = int(sequence.generate_state(1)[0])
    scenario = spec.scenario.with_p_passable(task.p).model_copy(update={"true_width": None})
    scenario = scenario.with_overrides(seed=mission_seed)
    width, _sampled, _noise = scenario.random_streams()
    return scenario, width, mission_seed


def run_task(spec: SweepSpec, task: SweepTask) -> TaskResult:
    """Run every strategy of ``spec`` on the task's world, on the virtual clock."""
    from ..mission import run_mission_sync  # noqa: PLC0415  (workers import lazily)

    scenario, true_width, mission_seed = task_world(spec, task)
    missions = []
    for strategy in spec.strategies:
        result = run_mission_sync(scenario, strategy=strategy, clock="virtual")
        if result.true_width != true_width:  # pragma: no cover - a change in Mission's sampling
            raise RuntimeError(
                f"the mission met width {result.true_width}, the sweep expected {true_width}"
            )
        missions.append(
            MissionRow(
                strategy=strategy,
                mission_time=result.mission_time,
                planning_time=result.planning_time,
                idle_time=result.idle_time,
                route=result.route,
                cycles=result.cycles,
                episodes=result.episodes,
                observations=len(result.observations),
                outcome=result.outcome,
            )
        )
    return TaskResult(task.p, task.sample, true_width, mission_seed, tuple(missions))
