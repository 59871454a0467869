"""The executive: schedules planning and action (section 5 of docs/model.md).

The planner runs as its own asyncio task and puts each :class:`~pacexec.CycleReport` on a
channel (:mod:`.channel`). The executive reads every report in order; for each it reads the
robot's position ``r``, tells the planner (``robot_moved``), sizes up the situation
(:func:`~pacexec.assess`) and asks its :class:`~pacexec.Strategy` two questions:

- the **commitment** criterion: stop refining now? (:class:`~pacexec.Verdict`)
- the **consistency** criterion: if not, where should the robot head during the next cycle?

Committing cancels the planner task, drives to FP*'s first observation point at ``v_max`` and
observes; "passable" goes through the gate, "impassable" takes the detour, "unknown" starts a
new planning episode from there with the posterior. A robot that wrongly believed "passable"
is stopped by the gate (:class:`~pacexec.SimulatedRobot` ends the move there) and detours.
With a strategy that ``preparing`` (docs/model.md, section 7) the planner prepares the episode
after an "unknown" outcome while the robot drives and observes (:mod:`.preparing`).

The class below reads as the mission's flow; robot calls and their deadlines are in
:mod:`.robot_calls`, motion in :mod:`.motion`, the books in :mod:`.ledger`, and every event goes
to an :class:`~pacexec._executive.events.EventSink` (a :class:`~pacexec.Trace`, for instance).

How a mission ends, whatever happens (``outcome`` and ``cause`` of the result; the
trace's last event, ``end``, has both)::

    situation                              what the executive does             outcome
    -------------------------------------  ----------------------------------  ---------
    a robot call raises or misses its      stop the robot; MotionError         fault
      deadline (call_timeout)
    the link to the robot drops            the same; the stop cannot reach     fault
                                             it (trace: stop-failed)
    an observation raises or misses its    observe again where it stands, up   -
      deadline                               to observe_retries more times
    ... every try fails before x*          observe_fallback "feasible" (the    normal
                                             default): drive to x*, observe
                                             there exactly, pass or detour
                                           observe_fallback "stop": stop;      fault
                                             ObservationError
    ... every try fails at x*              stop; ObservationError              fault
    the planner raises, or ends an         stop; PlannerError                  fault
      episode without any report
    no decision after max_episodes         stop; MissionError                  fault
    the task running run() is cancelled    stop; CancelledError propagates     cancelled
      (Ctrl-C, a watchdog, a TaskGroup)      (the result: partial())
    a criterion, or pacexec, raises        stop; the exception propagates      error

"stop" is ``robot.stop()`` within ``call_timeout`` (5 s if None), carried through to its end
even when the task is cancelled again meanwhile; the trace records ``stop`` with the reason
(``fault``, ``cancelled``, ``error``) or ``stop-failed``. The
planner's task is cancelled and awaited in every case, so no task outlives the mission.
"""

from __future__ import annotations

import asyncio
import math
from typing import Any, Generic, Literal

from .._clock import is_virtual
from .._errors import MissionError, ObservationError, PlannerError
from .._model.classification import Classification
from .._model.space import Point, WorldModel, at_or_past
from .._model.world import Belief
from .._planning.report import CycleReport, ForecastingEpisode, Planner, PlanningEpisode
from .._robot.protocol import Robot
from .channel import Channel, Finished, pump
from .criteria import CycleView, Verdict
from .events import (
    EventSink,
    NullSink,
    commit_fields,
    cycle_fields,
    cycle_record,
    on_mission_clock,
)
from .ledger import Ledger
from .looking import observe_here
from .motion import Motion
from .preparing import Preparing
from .results import NOT_TRACED, MissionResult, Outcome, RouteReason
from .robot_calls import RobotCalls
from .strategies import DEFAULT_STRATEGY, Strategy, consistency_name, get_strategy

__all__ = ["Executive", "Fallback"]

Fallback = Literal["feasible", "stop"]


def _check_arguments(
    world: object, planner: object, call_timeout: float | None, max_episodes: int, retries: int
) -> None:
    """Raise ValueError, naming the argument, for what no mission can run with."""
    if retries < 0:
        raise ValueError(f"observe_retries must be >= 0; got {retries}")
    if call_timeout is not None and not 0.0 < call_timeout < math.inf:
        raise ValueError(f"call_timeout must be positive and finite, or None; got {call_timeout}")
    if max_episodes < 1:
        raise ValueError(f"max_episodes must be at least 1; got {max_episodes}")
    planner_world = getattr(planner, "world", world)
    if planner_world is not world and planner_world != world:
        raise ValueError(
            f"the planner ({type(planner).__name__}) was built for another world than the "
            "executive's; build both from one world"
        )


class Executive(Generic[Point]):
    """Runs one mission: plans with ``planner``, drives ``robot``, decides with ``strategy``,
    knowing the world only as a :class:`~pacexec._model.space.WorldModel` (points its own).

    ``await executive.run()`` in any running loop, virtual or wall clock, beside other tasks;
    it returns the :class:`MissionResult`. ``trace`` is any :class:`EventSink`; ``seed`` and
    ``true_width`` are only recorded. One :meth:`run` an executive; how a mission ends,
    whatever happens, is the module docstring's table."""

    def __init__(
        self,
        world: WorldModel[Point],
        robot: Robot[Point],
        planner: Planner[Point],
        strategy: str | Strategy = DEFAULT_STRATEGY,
        *,
        trace: EventSink | None = None,
        call_timeout: float | None = 5.0,
        max_episodes: int = 1000,
        observe_retries: int = 2,
        observe_fallback: Fallback = "feasible",
        seed: int | None = None,
        true_width: float | None = None,
    ) -> None:
        _check_arguments(world, planner, call_timeout, max_episodes, observe_retries)
        if observe_fallback not in ("feasible", "stop"):
            raise ValueError(f"observe_fallback must be feasible or stop; got {observe_fallback!r}")
        self.world = world
        self.robot = robot
        self.planner = planner
        self.strategy = get_strategy(strategy).for_mission()
        self.strategy.check_planner(planner)
        self.call_timeout = call_timeout
        self.max_episodes = max_episodes
        self.observe_retries = observe_retries
        self.observe_fallback: Fallback = observe_fallback
        self.seed = seed
        self.true_width = true_width
        self._trace = trace
        self._sink: EventSink = NullSink() if trace is None else trace
        self._loop: asyncio.AbstractEventLoop | None = None
        self._clock_name: Literal["virtual", "wall"] = "virtual"
        self._books = Ledger(world=world, position=world.start_point())
        self._motion = Motion(
            RobotCalls(robot, call_timeout, world.as_point),
            self._books,
            self._sink,
            self._now,
            world.v_max,
        )
        self._result: MissionResult[Point] | None = None
        # planning while acting (docs/model.md, section 7): .preparing
        self._preparing = Preparing(
            planner, self.strategy.preparing, self._books, lambda: self._sink, self._now
        )

    async def run(self) -> MissionResult[Point]:
        """Run the mission to its end (or fault); on cancellation stop, trace it, re-raise."""
        if self._loop is not None:
            raise RuntimeError("an Executive runs one mission; make a new one")
        self._loop = asyncio.get_running_loop()
        self._motion.t0 = self._loop.time()
        self._clock_name = "virtual" if is_virtual(self._loop) else "wall"
        if self._trace is not None:
            self._sink = self._motion.sink = on_mission_clock(self._trace, self._now)
        try:
            await self._preparing.around(self._mission())
        except asyncio.CancelledError as exc:
            await self._end_early("cancelled", "cancelled", str(exc) or "the mission was cancelled")
            raise
        except MissionError as exc:
            return await self._end_early("fault", "fault", f"{type(exc).__name__}: {exc}")
        except Exception as exc:
            await self._end_early("error", "error", f"{type(exc).__name__}: {exc}")
            raise
        return self._finish("normal", None)

    def partial(self) -> MissionResult[Point]:
        """The result so far (outcome ``cancelled`` unless the mission has finished)."""
        if self._result is not None:
            return self._result
        return self._build("cancelled", "the mission did not finish")

    async def _mission(self) -> None:
        world, motion, books = self.world, self._motion, self._books
        books.start(await motion.calls.position())
        self._event(
            "mission",
            strategy=self.strategy.name,
            consistency=consistency_name(self.strategy),
            clock=self._clock_name,
            seed=self.seed,
            true_width=self.true_width,
            x=books.position,
        )
        belief = world.prior
        while True:
            if books.episodes >= self.max_episodes:
                raise MissionError(f"no decision after {self.max_episodes} planning episodes")
            books.episodes += 1
            point = await self._plan(books.episodes, belief)
            if point is None:  # FP* takes the hallway now: no look (docs/model.md, section 10)
                await self._take_detour("hallway-now")
                return
            await motion.drive(point, reason="observe")
            try:
                belief, verdict = await observe_here(world, motion, belief, self.observe_retries)
            except ObservationError as exc:
                exact = world.exact_point()
                if self.observe_fallback == "stop" or at_or_past(world, books.position, exact):
                    raise
                # The feasible plan: one exact observation, nothing from the planner.
                self._event(
                    "fallback", plan="feasible", x=books.position, target=exact, error=str(exc)
                )
                await motion.drive(exact, reason="fallback")
                belief, verdict = await observe_here(world, motion, belief, self.observe_retries)
            await self._preparing.stop(verdict, books.observations)
            if verdict != "unknown":
                await self._act(verdict)
                return

    async def _plan(self, number: int, belief: Belief) -> Point | None:
        """One planning episode; returns the observation point chosen at commit, or None when
        the commitment takes the hallway without looking."""
        began = self._now()
        self._books.begin_planning(began)
        x = await self._motion.read_position()
        self._event("episode", episode=number, x=x, mu=belief.mu, sigma=belief.sigma)
        try:
            episode = self._preparing.episode(x, belief, number)
        except Exception as exc:
            raise PlannerError(
                f"the planner raised {type(exc).__name__} starting episode {number}: {exc}"
            ) from exc
        channel: Channel = asyncio.Queue()
        task = asyncio.create_task(pump(episode, channel), name=f"pacexec-planner-{number}")
        last: CycleView[Point] | None = None
        try:
            while True:
                item = await channel.get()
                if isinstance(item, Finished):
                    if item.error is not None:
                        raise PlannerError(
                            f"the planner raised {type(item.error).__name__}: {item.error}"
                        ) from item.error
                    if last is None:
                        raise PlannerError("the planner ended its episode without a report")
                    # Iteration ended without an "exhausted" report: nothing left to refine.
                    view = self._assess(last.report, await self._motion.read_position())
                    self._commit(view, Verdict(True, "exhausted"))
                    if view.takes_hallway:
                        return None
                    self._preparing.start(episode)
                    return view.observation_point
                x = await self._motion.read_position()
                episode.robot_moved(x)
                last = view = self._assess(item, x)
                verdict = self.strategy.commitment(view)
                target = None if verdict.commit else self.strategy.consistency(view)
                self._log_cycle(view, verdict, target)
                if verdict.commit:
                    self._commit(view, verdict)
                    if view.takes_hallway:
                        return None
                    point = view.observation_point
                    if self.strategy.provisional and not (view.settled or item.exhausted):
                        self._tell_heading(episode, point)
                        point = await self._provisional(episode, channel, point)
                    self._preparing.start(episode)
                    return point
                self._tell_heading(episode, target)
                await self._motion.head_for(target, reason="consistency")
        finally:
            # Stop refining: the task must have finished before the episode can be closed
            # (an async generator cannot be closed while it is suspended in a cycle).
            task.cancel()
            await asyncio.wait([task])
            await episode.aclose()
            self._books.end_planning(began, self._now())

    async def _provisional(
        self, episode: PlanningEpisode[Point], channel: Channel, point: Point
    ) -> Point:
        """Drive to the committed observation point while the planner refines on, and switch
        to its FP* whenever that is a point still ahead: the commitment is final on arrival
        (``Strategy.provisional``). The planner drops what the robot passes (``robot_moved``),
        so its FP* is always one the robot can still reach."""
        motion, world = self._motion, self.world
        while True:
            await motion.head_for(point, reason="observe")
            x = await motion.read_position()
            while not at_or_past(world, x, point):
                get = asyncio.ensure_future(channel.get())
                done, _ = await asyncio.wait([get], timeout=world.distance(x, point) / world.v_max)
                if not done:  # arrived (or nearly): look again where the robot is
                    get.cancel()
                    x = await motion.read_position()
                    continue
                item = get.result()
                if isinstance(item, Finished):
                    await motion.drive(point, reason="observe")
                    return point
                x = await motion.read_position()
                episode.robot_moved(x)
                new = item.fp_star_first
                # a commitment to look stays one: the hallway is not taken after driving on
                passed = at_or_past(world, x, new)
                switch = not (item.fp_star_hallway or passed or world.same_point(new, point))
                target = new if switch else point
                self._tell_heading(episode, target)
                self._log_cycle(self._assess(item, x), Verdict(True, "provisional"), target)
                if switch:
                    self._event("recommit", x=x, was=point, observe_at=new)
                    point = new
                    break
            else:
                return point

    async def _act(self, verdict: Classification) -> None:
        """Go through the gate, or take the detour (also when the gate turns out too narrow)."""
        world, motion = self.world, self._motion
        if verdict == "passable":
            self._event("route", route="gate", reason="passable")
            self._books.route = "gate"
            self._books.route_reason = "passable"
            destination = world.destination("gate")
            end = await motion.drive(destination, reason="gate")
            if at_or_past(world, end, destination):
                return
            # The robot believed "passable" but the gate stopped it: detour from here.
            self._event("blocked", x=end)
        await self._take_detour("blocked" if verdict == "passable" else "impassable")

    async def _take_detour(self, reason: RouteReason) -> None:
        """Drive to the destination through the hallway; ``reason`` says why."""
        self._event("route", route="detour", reason=reason)
        self._books.route = "detour"
        self._books.route_reason = reason
        await self._motion.drive(self.world.destination("detour"), reason="detour")

    def _tell_heading(self, episode: PlanningEpisode[Point], target: Point | None) -> None:
        """Tell a planner that takes forecasts where the robot heads next (None: it stands),
        right after ``robot_moved``: the motion is :meth:`Motion.head_for`'s, at v_max."""
        if isinstance(episode, ForecastingEpisode):
            episode.robot_heading(self._motion.forecast(target))

    def _assess(self, report: CycleReport[Point], position: Point) -> CycleView[Point]:
        return self.strategy.assess(report, position, self.world, came_from=self._motion.came_from)

    def _log_cycle(self, view: CycleView[Point], verdict: Verdict, target: Point | None) -> None:
        self._books.cycle_log.append(cycle_record(view, verdict, target, self._now()))
        self._event("cycle", **cycle_fields(view, verdict, target))

    def _commit(self, view: CycleView[Point], verdict: Verdict) -> None:
        self._event("commit", **commit_fields(view, verdict))

    # -- time and results ------------------------------------------------------------------

    def _now(self) -> float:
        return 0.0 if self._loop is None else self._loop.time() - self._motion.t0

    def _event(self, name: str, **fields: Any) -> None:
        self._sink.event(name, **fields)

    async def _end_early(self, reason: str, outcome: Outcome, cause: str) -> MissionResult[Point]:
        """Stop the robot and finish the books. The stop runs shielded, so that a second cancel
        meanwhile cannot leave the robot driving; it is bounded by its deadline, so waiting
        for it cannot hang; the cancellation is raised once the stop is done."""
        halting = asyncio.ensure_future(self._motion.halt(reason))
        cancelled = False
        try:
            while not halting.done():
                try:
                    await asyncio.shield(halting)
                except asyncio.CancelledError:
                    cancelled = True
        finally:
            result = self._finish(outcome, cause)
        if cancelled:
            raise asyncio.CancelledError
        return result

    def _finish(self, outcome: Outcome, cause: str | None) -> MissionResult[Point]:
        self._books.close_move(self._books.position, self._now())
        result = self._result = self._build(outcome, cause)
        self._event("end", **{k: v for k, v in result.summary().items() if k not in NOT_TRACED})
        return result

    def _build(self, outcome: Outcome, cause: str | None) -> MissionResult[Point]:
        return self._books.result(
            strategy=self.strategy.name, consistency=consistency_name(self.strategy),
            clock=self._clock_name, seed=self.seed,
            true_width=self.true_width, outcome=outcome, cause=cause, now=self._now(),
        )  # fmt: skip
