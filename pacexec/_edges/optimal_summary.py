"""What ``python -m pacexec optimal SCENARIO`` prints: the optimal reference of its world."""

from __future__ import annotations

from .._errors import ScenarioError
from .._model.world import World
from .._planning.optimal import Resolution, check_solvable, optimal_plan
from .._planning.settings import PlannerSettings

__all__ = ["check_optimal", "optimal_summary"]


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
