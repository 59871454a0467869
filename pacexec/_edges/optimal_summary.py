"""What ``python -m pacexec optimal SCENARIO`` prints: the optimal reference of its world."""

from __future__ import annotations

from .._model.world import World
from .._planning.optimal import optimal_plan
from .._planning.settings import PlannerSettings

__all__ = ["optimal_summary"]


def optimal_summary(world: World, settings: PlannerSettings | None = None) -> dict[str, object]:
    """:meth:`~pacexec.OptimalResult.to_dict` of the optimal plan in ``world`` from x0.

    ``settings`` gives the candidate grid (a scenario's ``planner:`` section; default
    :class:`~pacexec.PlannerSettings`'s), so the reference is that of the planner it measures.
    """
    return optimal_plan(world, settings=settings).to_dict()
