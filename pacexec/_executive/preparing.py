"""Planning while acting: the executive's preparation hook (docs/model.md, section 7).

After a commit, while the robot drives to FP*'s first observation point and observes, a planner
that offers ``preparation(episode)`` (:class:`~pacexec.SlicedPlanner`) may work on the episode
that follows an "unknown" outcome. :class:`Preparing` holds that work for the executive:

- :meth:`Preparing.start` (after each commit, for a strategy with ``preparing``) runs the
  preparation as its own task;
- :meth:`Preparing.stop` (after each observation, and at the mission's end or fault) cancels
  it, keeping what it has done; after "unknown" it keeps the preparation's hint for the bin of
  the reading;
- :meth:`Preparing.episode` starts the next episode with that hint (``hint=``), once.

A preparation's interval counts as planning time (it is planning); it is idle time only where
the robot neither moves nor observes (:class:`~pacexec._executive.ledger.Ledger`).
"""

from __future__ import annotations

import asyncio
from collections.abc import Awaitable, Callable, Sequence, Sized
from typing import Any, Generic, Protocol

from .._model.classification import Classification
from .._model.space import Point
from .._model.world import Belief
from .._planning.report import Planner, PlanningEpisode
from .events import EventSink
from .ledger import Ledger
from .results import Observation

__all__ = ["Preparation", "Preparing"]


class Preparation(Protocol[Point]):
    """What a planner's ``preparation(episode)`` returns (:class:`pacexec._planning.hiding.prepare.
    Preparation` is one)."""

    evaluations: int
    charged: float

    @property
    def order(self) -> Sized:
        """What has been prepared so far (its length is reported)."""
        ...

    async def run(self) -> None:
        """Prepare, charging the clock, until done or cancelled."""

    def hint(self, x: Point, z: float) -> Point | None:
        """A likely first observation point for the episode after reading ``z`` at ``x``."""


class Preparing(Generic[Point]):
    """The preparation in flight (task and preparation) and the hint it left for the next
    episode; see the module docstring."""

    def __init__(
        self,
        planner: Planner[Point],
        enabled: bool,
        books: Ledger[Point],
        sink: Callable[[], EventSink],
        now: Callable[[], float],
    ) -> None:
        self.planner = planner
        self.enabled = enabled
        self._books = books
        self._sink = sink
        self._now = now
        self._preparation: Preparation[Point] | None = None
        self._task: asyncio.Task[None] | None = None
        self.hint_for_next: Point | None = None

    def _event(self, name: str, **fields: Any) -> None:
        self._sink().event(name, **fields)

    async def around(self, mission: Awaitable[None]) -> None:
        """Run ``mission``; a preparation still running at its end (or fault) is stopped."""
        try:
            await mission
        finally:
            await self.stop(None, ())

    def episode(self, x: Point, belief: Belief, number: int) -> PlanningEpisode[Point]:
        """The planner's episode, started from the prepared hint if there is one."""
        hint, self.hint_for_next = self.hint_for_next, None
        if hint is None:
            return self.planner.episode(x, belief, number=number)
        episode: PlanningEpisode[Point] = self.planner.episode(  # type: ignore[call-arg]
            x, belief, number=number, hint=hint
        )
        self._event("prepared-episode", episode=number, hint=hint)
        return episode

    def start(self, episode: PlanningEpisode[Point]) -> None:
        """After a commit: prepare the episode that follows "unknown", while FP* executes."""
        make = getattr(self.planner, "preparation", None)
        if not self.enabled or make is None:
            return
        preparation: Preparation[Point] | None = make(episode)
        if preparation is None:
            return
        self._preparation = preparation
        self._task = asyncio.create_task(self._run(preparation), name="pacexec-preparation")

    async def _run(self, preparation: Preparation[Point]) -> None:
        began = self._now()
        try:
            await preparation.run()
        finally:
            # preparing is planning: its interval counts as planning time
            self._books.planning.append((began, self._now()))
            self._event(
                "preparation", began=began, ended=self._now(), charged=preparation.charged,
                evaluations=preparation.evaluations, bins=len(preparation.order),
            )  # fmt: skip

    async def stop(
        self, verdict: Classification | None, observations: Sequence[Observation[Point]]
    ) -> None:
        """Stop the preparation (what it has done stays); after "unknown" keep its hint."""
        task, preparation = self._task, self._preparation
        self._task, self._preparation = None, None
        if task is None or preparation is None:
            return
        task.cancel()
        await asyncio.wait([task])
        if verdict == "unknown" and observations:
            last = observations[-1]
            self.hint_for_next = preparation.hint(last.position, last.measurement)
            self._event(
                "prepared", x=last.position, z=last.measurement, hint=self.hint_for_next,
                bins=len(preparation.order), evaluations=preparation.evaluations,
            )  # fmt: skip
