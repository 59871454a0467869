"""``pacexec learn SCENARIO ...``: the family of 2-D maps a learning run solves.

Each SCENARIO must be a ``world2d:`` scenario (loaded and checked as ``pacexec run`` loads it)
whose map has one gate; its ``world2d:`` section is a base map of the
:class:`~pacexec._planning.learning.family2d.MapFamily`, and the scenarios' planners must agree
on ``n_bins`` and ``min_reach`` (the family solves every map with them; the lattice spacing is
the family's own, drawn per map). Every mistake is a :class:`~pacexec._errors.ScenarioError`
naming the file and the field, or the option.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from .._errors import ScenarioError

if TYPE_CHECKING:
    from .._planning.learning.family2d import MapFamily

__all__ = ["QUICK_MAPS", "map_family"]

#: Maps of ``--quick`` (and its node sampling): seconds, for trying it out.
QUICK_MAPS = 4


def map_family(
    paths: Sequence[str | Path], *, maps: int | None, seed: int | None, quick: bool
) -> MapFamily:
    """The family over the ``world2d:`` scenarios at ``paths`` (``maps`` variations drawn with
    ``seed``; None: the family's defaults, or :data:`QUICK_MAPS` with ``quick``)."""
    from .._planning.learning.family2d import MapFamily  # noqa: PLC0415 (heavy: the planner)
    from .scenario import load_scenario  # noqa: PLC0415

    sections = []
    planners = []
    for path in paths:
        scenario = load_scenario(path)
        if scenario.world2d is None:
            raise ScenarioError(
                "world2d",
                "a corridor scenario (no world2d: section); `pacexec learn SCENARIO` learns on "
                "maps (without a scenario it learns on the corridor's grid)",
                source=str(path),
            )
        try:
            MapFamily.of([scenario.world2d])
        except ScenarioError as exc:
            raise ScenarioError(exc.field, exc.problem, source=str(path)) from None
        sections.append(scenario.world2d)
        planners.append((str(path), scenario.planner.n_bins, scenario.planner.min_reach))
    first = planners[0]
    for other in planners[1:]:
        if other[1:] != first[1:]:
            raise ScenarioError(
                "planner",
                f"n_bins={other[1]}, min_reach={other[2]:g}, but {first[0]} has "
                f"n_bins={first[1]}, min_reach={first[2]:g}; expected the same planner for "
                "every map of one data set",
                source=other[0],
            )
    fields: dict[str, int] = {"n_bins": first[1]}
    if quick:
        fields.update(n_maps=QUICK_MAPS, nodes_per_scenario=600, nodes_per_set=400)
    if maps is not None:
        fields["n_maps"] = maps
    if seed is not None:
        fields["seed"] = seed
    return MapFamily.of(sections, min_reach=first[2], **fields)
