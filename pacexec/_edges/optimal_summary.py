"""What ``python -m pacexec optimal SCENARIO`` prints: the optimal reference of its world."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._errors import ScenarioError
from .._model.world import World
from .._planning.optimal import Resolution, check_solvable, optimal_plan
from .._planning.settings import PlannerSettings

if TYPE_CHECKING:
    from .scenario import Scenario

__all__ = [
    "check_optimal",
    "check_scenario_optimal",
    "optimal_summary",
    "scenario_optimal_cost",
    "scenario_optimal_summary",
]


def check_optimal(world: World, settings: PlannerSettings, *, source: str | None = None) -> None:
    """ScenarioError unless the optimal reference of ``world`` can be solved in bounded time.

    Called before ``pacexec optimal`` or a sweep starts: a grid too fine for the dynamic
    programme (its time grows as n_grid^2) is refused in one line rather than run for minutes.
    """
    try:
        check_solvable(settings.n_grid, Resolution())
    except ValueError as exc:
        raise ScenarioError("planner.n_grid", str(exc), source=source) from None
    try:
        check_solvable(2, Resolution(), world.prior)
    except ValueError as exc:
        raise ScenarioError("world.sigma0", str(exc), source=source) from None


def optimal_summary(world: World, settings: PlannerSettings | None = None) -> dict[str, object]:
    """:meth:`~pacexec.OptimalResult.to_dict` of the optimal plan in ``world`` from x0.

    ``settings`` gives the candidate grid (a scenario's ``planner:`` section; default
    :class:`~pacexec.PlannerSettings`'s), so the reference is that of the planner it measures.
    ``optimal_cost`` follows the world's ``detour_now``; ``hallway_first``, ``hallway_cost``,
    ``looking_cost`` and ``forced_look_cost`` (the optimum with ``detour_now`` false) show where
    looking pays. ``first_observation`` is the first look of the best plan that looks, also
    when ``hallway_first`` (see :class:`~pacexec.OptimalResult`).
    """
    return optimal_plan(world, settings=settings).to_dict()


# -- a scenario's optimum: the corridor's, or a map's (docs/model.md, section 8) -------------


def check_scenario_optimal(scenario: Scenario, *, source: str | None = None) -> None:
    """:func:`check_optimal` of the scenario's world: the corridor's, or the 2-D reference's
    size on a ``world2d:`` map (its looks at the default resolution)."""
    on_map = scenario.map_world
    if on_map is None:
        check_optimal(scenario.world, scenario.planner, source=source)
        return
    from .._planning.optimal2d import DEFAULT_RESOLUTION  # noqa: PLC0415
    from .._planning.optimal2d import check_solvable as check_solvable2d  # noqa: PLC0415
    from .._planning.optimal2d.problem import GateProblem  # noqa: PLC0415

    looks = GateProblem.from_map(on_map.map2d, on_map.gate).n_looks
    try:
        check_solvable2d(looks, DEFAULT_RESOLUTION)
    except ValueError as exc:
        raise ScenarioError("planner.spacing", str(exc), source=source) from None


def scenario_optimal_summary(scenario: Scenario) -> dict[str, object]:
    """What ``pacexec optimal`` prints: :func:`optimal_summary` on the corridor, the 2-D
    reference's :meth:`~pacexec.OptimalResult2D.to_dict` on a map (from its start, with the
    forced look beside it)."""
    on_map = scenario.map_world
    if on_map is None:
        return optimal_summary(scenario.world, scenario.planner)
    from .._planning.optimal2d import optimal_plan2d  # noqa: PLC0415

    return optimal_plan2d(on_map.map2d, detour_now=on_map.detour_now, gate=on_map.gate).to_dict()


def scenario_optimal_cost(scenario: Scenario) -> float:
    """The optimal reference's expected cost in the scenario's world under its ``detour_now``
    (the forced look not solved beside it): a sweep's denominator."""
    on_map = scenario.map_world
    if on_map is None:
        from .._planning.optimal import optimal_plan  # noqa: PLC0415

        return optimal_plan(
            scenario.world, settings=scenario.planner, estimate_error=False, forced_look=False
        ).optimal_cost
    from .._planning.optimal2d import optimal_plan2d  # noqa: PLC0415

    return optimal_plan2d(
        on_map.map2d, detour_now=on_map.detour_now, gate=on_map.gate, forced_look=False
    ).optimal_cost
