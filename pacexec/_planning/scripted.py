"""A planner test double: it replays the cycle reports a test gives it.

Published in :mod:`pacexec.testing`, for testing an executive, a strategy's criteria or a robot
without the real planner: the test says exactly what each planning cycle reports, and when.
"""

from __future__ import annotations

import asyncio
import math
from collections.abc import AsyncIterator, Sequence
from dataclasses import dataclass, field
from typing import Generic

from .._model.space import Point
from .._model.world import Belief
from .report import CycleReport, PlanningEpisode

__all__ = ["ScriptedEpisode", "ScriptedPlanner", "cycle_report"]


def cycle_report(
    cycle: int,
    fss: Sequence[float],
    fp_star_first: float,
    *,
    min_c_new: float = 50.0,
    c_fp_star: float = 60.0,
    c_exp_next: float = 0.0,
    cycle_time: float = 1.0,
    p_star: float | None = None,
    exhausted: bool = False,
    episode: int = 1,
    origin: float = 0.0,
    fp_star_hallway: bool = False,
) -> CycleReport[float]:
    """A :class:`~pacexec.CycleReport` with defaults for what a test does not care about.

    ``p_star`` defaults to the first FSS point; ``min_c_new`` is ``inf`` for an empty FSS;
    ``fp_star_hallway`` says FP* takes the hallway now (``fp_star_first`` is then the robot's
    position at the report).
    """
    points = tuple(float(x) for x in fss)
    return CycleReport(
        episode=episode,
        cycle=cycle,
        origin=origin,
        fss=points,
        p_star=p_star if p_star is not None else (points[0] if points else None),
        min_c_new=min_c_new if points else math.inf,
        c_fp_star=c_fp_star,
        fp_star_first=fp_star_first,
        c_exp_next=c_exp_next,
        cycle_time=cycle_time,
        exhausted=exhausted,
        fp_star_hallway=fp_star_hallway,
    )


class ScriptedEpisode(Generic[Point]):
    """Replays ``reports`` in order; each cycle first sleeps its report's ``cycle_time``.

    After the last report the iteration ends, or raises ``fail`` if one is given. It records
    the positions it was told of (:attr:`moved`) and whether it was closed (:attr:`closed`).
    """

    def __init__(
        self, reports: Sequence[CycleReport[Point]], fail: Exception | None = None
    ) -> None:
        self._reports = list(reports)
        self._fail = fail
        self.moved: list[Point] = []
        self.closed = False

    def __aiter__(self) -> AsyncIterator[CycleReport[Point]]:
        """The episode is its own iterator."""
        return self

    async def __anext__(self) -> CycleReport[Point]:
        """The next report, after its cycle time has passed on the running loop's clock."""
        if not self._reports:
            if self._fail is not None:
                raise self._fail
            raise StopAsyncIteration
        item = self._reports.pop(0)
        await asyncio.sleep(item.cycle_time)
        return item

    def robot_moved(self, position: Point) -> None:
        """Record where the executive said the robot is."""
        self.moved.append(position)

    async def aclose(self) -> None:
        """Record that the executive closed the episode."""
        self.closed = True


@dataclass
class ScriptedPlanner(Generic[Point]):
    """A :class:`~pacexec.Planner` with one list of reports per planning episode.

    ``scripts[i]`` is what episode ``i + 1`` reports; ``fail`` is raised by every episode after
    its last report. :attr:`started` records how each episode was started (position, belief,
    number) and :attr:`episodes` the episodes themselves::

        planner = ScriptedPlanner([[cycle_report(0, (5.0, 7.0), 10.0, c_exp_next=4.0),
                                    cycle_report(1, (10.0,), 10.0)]])
    """

    scripts: list[list[CycleReport[Point]]]
    fail: Exception | None = None
    reports_slices: bool = False
    """Say that the scripts hold partial cycles (so slicing strategies accept the planner)."""
    started: list[tuple[Point, Belief, int]] = field(default_factory=list)
    episodes: list[ScriptedEpisode[Point]] = field(default_factory=list)

    def episode(
        self, position: Point, belief: Belief, *, number: int = 1
    ) -> PlanningEpisode[Point]:
        """Start episode ``number``, which replays ``scripts[number - 1]``."""
        if not 1 <= number <= len(self.scripts):
            raise IndexError(
                f"episode {number} was started, but the planner has scripts for episodes 1 to "
                f"{len(self.scripts)}"
            )
        self.started.append((position, belief, number))
        episode = ScriptedEpisode(self.scripts[number - 1], self.fail)
        self.episodes.append(episode)
        return episode
