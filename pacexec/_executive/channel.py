"""The channel between the planner task and the executive.

An unbounded :class:`asyncio.Queue`, so the planner never waits for the executive and no report
is ever dropped; the planner task puts each report on it, then :class:`Finished`.
"""

from __future__ import annotations

import asyncio
from dataclasses import dataclass
from typing import Any

from .._model.space import Point
from .._planning.report import CycleReport, PlanningEpisode

__all__ = ["Channel", "Finished", "pump"]


@dataclass(frozen=True, slots=True)
class Finished:
    """Put on the channel when the planner's iteration ends (``error`` if it raised)."""

    error: Exception | None


Channel = asyncio.Queue[CycleReport[Any] | Finished]
"""Reports of any world's points (the executive reads them as its world's)."""


async def pump(episode: PlanningEpisode[Point], channel: Channel) -> None:
    """The planner task: run the episode's cycles, putting each report on the channel."""
    try:
        async for report in episode:
            channel.put_nowait(report)
    except Exception as exc:  # handed to the executive, which raises PlannerError
        channel.put_nowait(Finished(exc))
        return
    channel.put_nowait(Finished(None))
