"""Commanding the robot's motion and keeping the books of it.

The executive retargets the robot after each planner report (:meth:`Motion.head_for`, which
returns at once) and waits for arrival only when it has nothing else to do
(:meth:`Motion.drive`). Every move is entered in the :class:`~pacexec._executive.ledger.Ledger`
as it ends, so a move cut short by a retarget, a stop or the end of the mission is counted as
far as it went.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Generic

from .._errors import MissionError
from .._model.space import Point
from .._planning.report import Forecast
from .events import EventSink
from .ledger import Ledger, Move
from .robot_calls import RobotCalls

__all__ = ["Motion"]


class Motion(Generic[Point]):
    """The robot's commanded target, its calls, and the ledger they write to."""

    def __init__(
        self,
        calls: RobotCalls[Point],
        ledger: Ledger[Point],
        sink: EventSink,
        now: Callable[[], float],
        v_max: float,
    ) -> None:
        self.calls = calls
        self.ledger = ledger
        self.sink = sink
        self.now = now
        self.v_max = v_max
        self.target: Point | None = None
        self.came_from: Point | None = None
        """Where the robot's last move began (None before it first moved): its heading is
        away from there, also once it stands."""
        self.t0 = 0.0
        """The loop time at which the mission began (arrival times come on the loop's clock)."""

    def forecast(self, target: Point | None) -> Forecast[Point]:
        """How the robot moves once :meth:`head_for` ``target``: towards it at v_max, or
        standing for None."""
        return Forecast.standing() if target is None else Forecast(target, self.v_max)

    async def read_position(self) -> Point:
        self.ledger.position = await self.calls.position()
        return self.ledger.position

    async def head_for(self, target: Point | None, *, reason: str) -> None:
        """Command the robot towards ``target`` (stand still for None) unless it already is."""
        if target == self.target:
            return
        x = await self.read_position()
        t_read = self.now()
        if target is None:
            move = self.ledger.move
            # a robot with inertia brakes: the stop gets the arrival's deadline
            travel = 0.0 if move is None else max(move.eta - t_read, 0.0)
            self.ledger.close_move(x, t_read)
            self.target = target
            x = await self.calls.stop(travel)
            self.sink.event("stop", x=x, reason=reason)
            return
        self.target = target
        self.came_from = x
        eta = await self.calls.move_to(target, self.v_max) - self.t0
        now = self.now()
        # The old move drove on while the command was on its way (a slow link, a late answer).
        start = self.ledger.redirect(x, t_read, now)
        self.ledger.move = Move(now, start, max(eta, now), target)
        self.sink.event("retarget", x=x, target=target, speed=self.v_max, eta=eta, reason=reason)

    async def drive(self, target: Point, *, reason: str) -> Point:
        """Drive to ``target`` and wait for the move to end; return where it ended."""
        await self.head_for(target, reason=reason)
        move = self.ledger.move
        if move is not None:
            end = await self.calls.arrived(max(move.eta - self.now(), 0.0))
        else:
            end = await self.read_position()
        self.ledger.close_move(end, self.now())
        self.target = None
        self.ledger.position = end
        self.sink.event("arrival", x=end, target=target)
        return end

    async def halt(self, reason: str) -> None:
        """Stop the robot on the way out of an abnormal end, within a deadline; never raises."""
        try:
            x = await self.calls.halt()
        except MissionError as exc:
            self.sink.event("stop-failed", reason=reason, error=str(exc))
            return
        self.ledger.close_move(x, self.now())
        self.ledger.position = x
        self.target = None
        self.sink.event("stop", x=x, reason=reason)
