"""Simulated missions wired from a scenario: a simulated robot, a planner and an executive.

This is the edge where a scenario file becomes a running mission; the executive itself knows
neither scenarios nor trace files.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Literal

from .._clock import run
from .._executive import (
    ConsistencyName,
    EventSink,
    Executive,
    MissionResult,
    Strategy,
    get_strategy,
    with_consistency,
)
from .._model.candidates import PlanningWorld
from .._planning import Planner, Timing
from .._robot import FaultyRobot, IRSimRobot, MapRobot, Robot, SimulatedRobot
from .scenario import RobotKind, Scenario

__all__ = [
    "Mission",
    "PlannerFactory",
    "RobotKind",
    "anytime_planner",
    "run_mission",
    "run_mission_sync",
    "sliced_planner_factory",
]


PlannerFactory = Callable[[Any, Timing, Scenario], Planner[Any]]
"""Makes the planner of a mission from its world, planner timing and scenario."""


def anytime_planner(world: PlanningWorld[Any], timing: Timing, scenario: Scenario) -> Planner[Any]:
    """The default planner factory: pacexec's :class:`~pacexec.AnytimePlanner`."""
    # The planner and its predictor are heavy; load them on use.
    from .._planning.planner import AnytimePlanner  # noqa: PLC0415
    from .._planning.predictor import DataSet, KnnPredictor  # noqa: PLC0415

    settings = scenario.planner
    predictor = None if settings.data is None else KnnPredictor(DataSet.load(settings.data))
    planner: Planner[Any] = AnytimePlanner(
        world, predictor, settings=settings.model_copy(update={"timing": timing})
    )
    return planner


def sliced_planner_factory(
    guess: Literal["coarse", "nearest"] = "coarse",
    confirm: Literal["bracket", "likely"] = "bracket",
    refine: Literal["sliced", "whole"] = "sliced",
) -> PlannerFactory:
    """A planner factory making :class:`~pacexec.SlicedPlanner` (docs/model.md, section 7)."""

    def factory(world: PlanningWorld[Any], timing: Timing, scenario: Scenario) -> Planner[Any]:
        from .._planning.hiding.slicing import SlicedPlanner  # noqa: PLC0415
        from .._planning.predictor import DataSet, KnnPredictor  # noqa: PLC0415

        settings = scenario.planner
        predictor = None if settings.data is None else KnnPredictor(DataSet.load(settings.data))
        planner: Planner[Any] = SlicedPlanner(
            world,
            predictor,
            settings=settings.model_copy(update={"timing": timing}),
            guess=guess,
            confirm=confirm,
            refine=refine,
        )
        return planner

    return factory


class Mission:
    """A simulated mission built from a scenario: a simulated robot (:class:`SimulatedRobot`
    on the corridor, :class:`MapRobot` on a ``world2d:`` map), a planner, an :class:`Executive`.

    ``seed`` and ``true_width`` override the scenario's; without a true width (in either) the
    width is sampled from the prior with the seed (:meth:`Scenario.random_streams`). ``planner``
    replaces the factory of the planner (tests pass a scripted one); without it a strategy with
    ``slicing`` plans with :func:`sliced_planner_factory`, the others with
    :func:`anytime_planner`. The scenario's ``faults:``
    wrap the robot in a :class:`~pacexec.FaultyRobot` (seeded by the plan's seed, else the
    mission's); :attr:`robot` stays the simulated robot itself. ``robot="irsim"`` drives a
    map with IR-SIM's differential-drive robot instead of the ideal one (docs/robot.md);
    None: the scenario's ``robot``. ``consistency`` names the consistency criterion that
    replaces the strategy's own (:func:`~pacexec.with_consistency`); None: the scenario's
    ``consistency``, and where that is None too, the strategy's own.
    """

    def __init__(
        self,
        scenario: Scenario,
        *,
        strategy: str | Strategy | None = None,
        seed: int | None = None,
        true_width: float | None = None,
        trace: EventSink | None = None,
        planner: PlannerFactory | None = None,
        robot: RobotKind | None = None,
        consistency: ConsistencyName | None = None,
    ) -> None:
        self.scenario = scenario.with_overrides(
            seed=seed, true_width=true_width, consistency=consistency
        )
        self.strategy = get_strategy(self.scenario.strategy if strategy is None else strategy)
        if self.scenario.consistency is not None:
            self.strategy = with_consistency(self.strategy, self.scenario.consistency)
        on_map = self.scenario.map_world
        world: PlanningWorld[Any] = self.scenario.world if on_map is None else on_map
        width, self.width_sampled, noise = self.scenario.random_streams()
        self.true_width = width
        self.robot: SimulatedRobot | MapRobot | IRSimRobot
        robot = self.scenario.robot if robot is None else robot
        if on_map is None:
            if robot != "ideal":
                raise ValueError(f"robot {robot!r} drives a map (world2d:) only")
            self.robot = SimulatedRobot(self.scenario.world, true_width=width, rng=noise)
        elif robot == "irsim":
            self.robot = IRSimRobot(on_map, true_width=width, rng=noise)
        else:
            self.robot = MapRobot(on_map, true_width=width, rng=noise)
        self.world = world
        faults = self.scenario.faults
        driven: Robot[Any] = self.robot
        if faults.rules:
            driven = FaultyRobot(self.robot, faults, seed=self.scenario.seed)
        timing = self.strategy.planner_timing or self.scenario.planner.timing
        factory = planner or anytime_planner
        if planner is None and self.strategy.slicing:  # docs/model.md, section 7
            factory = sliced_planner_factory(self.strategy.guess, refine=self.strategy.refine)
        self.planner = factory(world, timing, self.scenario)
        settings = self.scenario.executive
        self.executive = Executive(
            world,
            driven,
            self.planner,
            self.strategy,
            trace=trace,
            call_timeout=settings.call_timeout,
            max_episodes=settings.max_episodes,
            observe_retries=settings.observe_retries,
            observe_fallback=settings.observe_fallback,
            seed=self.scenario.seed,
            true_width=width,
        )

    async def run(self) -> MissionResult[Any]:
        """Run the mission on the running loop."""
        return await self.executive.run()

    def partial(self) -> MissionResult[Any]:
        """The result so far (for an interrupted run)."""
        return self.executive.partial()


async def run_mission(
    scenario: Scenario,
    *,
    strategy: str | Strategy | None = None,
    seed: int | None = None,
    true_width: float | None = None,
    trace: EventSink | None = None,
    planner: PlannerFactory | None = None,
    robot: RobotKind | None = None,
    consistency: ConsistencyName | None = None,
) -> MissionResult[Any]:
    """Run one simulated mission of ``scenario`` on the running loop."""
    mission = Mission(
        scenario,
        strategy=strategy,
        seed=seed,
        true_width=true_width,
        trace=trace,
        planner=planner,
        robot=robot,
        consistency=consistency,
    )
    return await mission.run()


def run_mission_sync(
    scenario: Scenario,
    *,
    strategy: str | Strategy | None = None,
    clock: Literal["virtual", "wall"] | None = None,
    seed: int | None = None,
    true_width: float | None = None,
    trace: EventSink | None = None,
    planner: PlannerFactory | None = None,
    robot: RobotKind | None = None,
    consistency: ConsistencyName | None = None,
) -> MissionResult[Any]:
    """Run one simulated mission of ``scenario`` on its own loop (``clock``: the scenario's)."""
    mission = run_mission(
        scenario,
        strategy=strategy,
        seed=seed,
        true_width=true_width,
        trace=trace,
        planner=planner,
        robot=robot,
        consistency=consistency,
    )
    return run(mission, clock=scenario.clock if clock is None else clock)
