"""The executive: schedules planning and action (section 5 of the model page).

The planner runs as its own asyncio task and puts each :class:`~pacexec.CycleReport` on a
channel (an unbounded :class:`asyncio.Queue`, so the planner never waits for the executive and
no report is ever dropped). The executive reads every report in order; for each it reads the
robot's position ``r``, tells the planner (``robot_moved``), sizes up the situation
(:func:`assess`) and asks its :class:`Strategy` two questions:

- the **commitment** criterion: stop refining now? (:class:`Verdict`)
- the **consistency** criterion: if not, where should the robot head during the next cycle?

Committing cancels the planner task, drives to FP*'s first observation point at ``v_max`` and
observes; "passable" goes through the gate, "impassable" takes the detour, "unknown" starts a
new planning episode from there with the posterior. A robot that wrongly believed "passable"
is stopped by the gate (:class:`~pacexec.SimulatedRobot` ends the move there) and detours.

The four built-in strategies share all of this and differ only in their two criteria:

=============  ===============================  =============================================
strategy       consistency (where to head)      commitment (when to stop refining)
=============  ===============================  =============================================
``parallel``   target_min                       the paper's cases 1 / 2-a / 2-b
``sequential`` stand still                      min C_new + C_exp >= C_FP*
``oracle``     target_min                       never, until settled or exhausted; its
                                                planner runs with ``timing="none"``
``naive``      p*'s first observation point     the paper's cases 1 / 2-a / 2-b
=============  ===============================  =============================================

Every strategy commits at once when the FSS is empty or holds only FP*'s first observation
point ("settled"), and when the planner has nothing left to refine ("exhausted").

Time bookkeeping (all from the running loop): ``mission_time = motion_time +
observation_time + idle_time``, where idle is the time the robot stands while a planning
episode runs, and ``planning_time`` is the time from the start of each episode to its commit.
"""

from __future__ import annotations

import asyncio
from collections.abc import Awaitable, Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal, Protocol, TypeVar

from .._clock.loop import is_virtual, run
from .._errors import MissionError, MotionError, ObservationError, PlannerError
from .._robot.faults import FaultyRobot
from .._robot.simulated import Robot, SimulatedRobot, detour_destination, gate_destination
from .._planning.report import CycleReport, Planner, PlanningEpisode
from .._edges.trace import Trace
from .._model.world import Belief, World, posterior, vision_sigma

if TYPE_CHECKING:
    from .._edges.scenario import Scenario

__all__ = [
    "STRATEGIES",
    "Classification",
    "Commitment",
    "Consistency",
    "CycleRecord",
    "CycleView",
    "Executive",
    "Mission",
    "MissionResult",
    "Observation",
    "PlannerFactory",
    "Strategy",
    "Verdict",
    "anytime_planner",
    "assess",
    "classify",
    "free_commitment",
    "get_strategy",
    "paper_commitment",
    "run_mission",
    "run_mission_sync",
    "sequential_commitment",
    "stand_still",
    "towards_p_star",
    "towards_target_min",
]

T = TypeVar("T")

Classification = Literal["passable", "impassable", "unknown"]
"""What an observation tells the robot about the gate (the paper's Fig. 4)."""
Route = Literal["gate", "detour"]
Outcome = Literal["normal", "cancelled", "fault"]
Timing = Literal["modelled", "measured", "none"]
Fallback = Literal["feasible", "stop"]

#: The deadline [s] of the stop sent on the way out when ``call_timeout`` is None.
HALT_TIMEOUT = 5.0

#: Positions closer than this [m] are the same point (robots arrive exactly, floats do not).
EPS = 1e-9


def classify(world: World, belief: Belief) -> Classification:
    """The paper's Fig. 4: passable if mu - k s > W, impassable if mu + k s < W.

    A width known exactly (``sigma == 0``, after observing at x*) is never "unknown": a gate
    exactly as wide as the robot does not let it through, so it is impassable.
    """
    if belief.sigma == 0.0:
        return "passable" if belief.mu > world.robot_width else "impassable"
    margin = world.k * belief.sigma
    if belief.mu - margin > world.robot_width:
        return "passable"
    if belief.mu + margin < world.robot_width:
        return "impassable"
    return "unknown"


# -- the situation at the end of a cycle, and the two criteria -------------------------------


@dataclass(frozen=True, slots=True, kw_only=True)
class CycleView:
    """What a criterion sees at the end of a cycle, with the robot at ``position``.

    Distances are in metres, times in seconds; see section 5 of the model page.
    """

    report: CycleReport
    position: float
    """The robot position r when the report was read."""
    v_max: float
    target_min: float
    """The nearest of the FSS points and FP*'s first observation point that is not behind r."""
    d_to_min: float
    """target_min - r (>= 0)."""
    d_all: float
    """v_max * C_exp of the next cycle: how far the robot could drive while it runs."""
    penalty: float
    """(D_all - D_to_min) / v_max when positive, else 0: the time the robot would stand."""
    settled: bool
    """The FSS is empty or holds only FP*'s first observation point: nothing left to decide."""

    @property
    def observation_point(self) -> float:
        """Where committing now would observe: FP*'s first point, or r if the robot passed it."""
        return max(self.report.fp_star_first, self.position)


def assess(report: CycleReport, position: float, v_max: float) -> CycleView:
    """Size up a report for a robot at ``position`` (the quantities of section 5)."""
    points = (*report.fss, report.fp_star_first)
    ahead = [p for p in points if p >= position - EPS]
    # Nothing ahead can only happen to a strategy that drove past FP*'s first point (naive);
    # then the robot is its own nearest point and must not move on.
    target_min = max(min(ahead), position) if ahead else position
    d_to_min = target_min - position
    d_all = v_max * report.c_exp_next
    penalty = max(d_all - d_to_min, 0.0) / v_max
    fss = report.fss
    settled = not fss or (len(fss) == 1 and abs(fss[0] - report.fp_star_first) <= EPS)
    return CycleView(
        report=report,
        position=position,
        v_max=v_max,
        target_min=target_min,
        d_to_min=d_to_min,
        d_all=d_all,
        penalty=penalty,
        settled=settled,
    )


@dataclass(frozen=True, slots=True)
class Verdict:
    """A commitment criterion's answer; ``case`` names the rule that decided (for the trace)."""

    commit: bool
    case: str


class Consistency(Protocol):
    """Where the robot heads during the next cycle; ``None`` means stand still."""

    def __call__(self, view: CycleView, /) -> float | None:
        """Return the point to head for during the next cycle, or None to stand still."""
        ...


class Commitment(Protocol):
    """Whether to stop refining and execute FP* now."""

    def __call__(self, view: CycleView, /) -> Verdict:
        """Return whether to commit now, and the name of the rule that decided."""
        ...


def _settled_or_exhausted(view: CycleView) -> Verdict | None:
    if view.settled:
        return Verdict(True, "commit-at-once")
    if view.report.exhausted:
        return Verdict(True, "exhausted")
    return None


def paper_commitment(view: CycleView) -> Verdict:
    """Section 5: case 1 (D_all <= D_to_min), 2-a (min C_new + penalty <= C_FP*), else 2-b."""
    if (early := _settled_or_exhausted(view)) is not None:
        return early
    if view.d_all <= view.d_to_min:
        return Verdict(False, "1")
    if view.report.min_c_new + view.penalty <= view.report.c_fp_star:
        return Verdict(False, "2-a")
    return Verdict(True, "2-b")


def sequential_commitment(view: CycleView) -> Verdict:
    """Refine while min C_new + C_exp < C_FP* (the gain beats the next step's time)."""
    if (early := _settled_or_exhausted(view)) is not None:
        return early
    report = view.report
    if report.min_c_new + report.c_exp_next < report.c_fp_star:
        return Verdict(False, "refine")
    return Verdict(True, "commit")


def free_commitment(view: CycleView) -> Verdict:
    """Planning costs nothing: refine until settled or exhausted (the oracle)."""
    if (early := _settled_or_exhausted(view)) is not None:
        return early
    return Verdict(False, "free")


def towards_target_min(view: CycleView) -> float | None:
    """The paper's consistency criterion: head for target_min (stop there if it is reached)."""
    return view.target_min


def stand_still(view: CycleView) -> float | None:
    """The sequential baseline: the robot does not move while it plans."""
    return None


def towards_p_star(view: CycleView) -> float | None:
    """Naive interleaving: head for p*'s first observation point, whatever lies before it.

    This ignores the consistency criterion: the robot may pass other FSS points and FP*'s
    first observation point (the planner drops what is behind the robot). It stops at p* if it
    gets there, and it never turns back: when p* is behind it (or the FSS is empty) it stands.
    If it has passed FP*'s first point when it commits, it observes where it stands.
    """
    p_star = view.report.p_star
    if p_star is None or p_star < view.position - EPS:
        return None
    return p_star


@dataclass(frozen=True, slots=True)
class Strategy:
    """A way of scheduling planning and action: two criteria and, optionally, planner timing.

    Bring your own by combining your criteria, e.g.
    ``Strategy("cautious", consistency=stand_still, commitment=paper_commitment)``.
    """

    name: str
    consistency: Consistency
    commitment: Commitment
    planner_timing: Timing | None = None
    """Overrides the scenario's planner timing (the oracle plans with ``"none"``)."""


STRATEGIES: dict[str, Strategy] = {
    "parallel": Strategy("parallel", towards_target_min, paper_commitment),
    "sequential": Strategy("sequential", stand_still, sequential_commitment),
    "oracle": Strategy("oracle", towards_target_min, free_commitment, planner_timing="none"),
    "naive": Strategy("naive", towards_p_star, paper_commitment),
}
"""The built-in strategies by name."""


def get_strategy(strategy: str | Strategy) -> Strategy:
    """A built-in strategy by name (or ``strategy`` itself); ValueError names the choices."""
    if isinstance(strategy, Strategy):
        return strategy
    try:
        return STRATEGIES[strategy]
    except KeyError:
        choices = ", ".join(STRATEGIES)
        raise ValueError(f"unknown strategy {strategy!r}; expected one of {choices}") from None


# -- the result -------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, kw_only=True)
class Observation:
    """One observation of the gate and what the robot concluded from it."""

    position: float
    time: float
    """Mission time at which the observation ended [s]."""
    measurement: float
    classification: Classification
    mu: float
    """Posterior mean of the gate width after the observation [m]."""
    sigma: float
    """Posterior standard deviation after the observation [m]."""

    def as_dict(self) -> dict[str, Any]:
        return {
            "position": self.position,
            "time": self.time,
            "measurement": self.measurement,
            "classification": self.classification,
            "mu": self.mu,
            "sigma": self.sigma,
        }


@dataclass(frozen=True, slots=True, kw_only=True)
class CycleRecord:
    """One planner report as the executive read it (for charts such as Fig. 11)."""

    episode: int
    cycle: int
    time: float
    position: float
    fss: tuple[float, ...]
    p_star: float | None
    target: float | None
    case: str


@dataclass(frozen=True, slots=True, kw_only=True)
class MissionResult:
    """What happened in one mission. Times are mission times [s], distances metres."""

    strategy: str
    clock: Literal["virtual", "wall"]
    seed: int | None
    true_width: float | None
    outcome: Outcome
    """``normal``, ``cancelled`` (the run was interrupted) or ``fault`` (see ``cause``)."""
    cause: str | None
    mission_time: float
    planning_time: float
    idle_time: float
    """Time the robot stood still while a planning episode ran."""
    motion_time: float
    observation_time: float
    distance: float
    position: float
    """Where the robot was at the end (the destination's line coordinate when normal)."""
    cycles: int
    episodes: int
    observations: tuple[Observation, ...]
    route: Route | None
    """``gate`` or ``detour``; None if the mission did not get that far."""
    path: tuple[tuple[float, float], ...] = field(repr=False)
    """(time, position) waypoints of the robot; straight lines between them."""
    cycle_log: tuple[CycleRecord, ...] = field(repr=False)

    def summary(self) -> dict[str, Any]:
        """A JSON-ready summary (everything but the path and the cycle log)."""
        return {
            "strategy": self.strategy,
            "clock": self.clock,
            "seed": self.seed,
            "true_width": self.true_width,
            "outcome": self.outcome,
            "cause": self.cause,
            "mission_time": self.mission_time,
            "planning_time": self.planning_time,
            "idle_time": self.idle_time,
            "motion_time": self.motion_time,
            "observation_time": self.observation_time,
            "distance": self.distance,
            "position": self.position,
            "cycles": self.cycles,
            "episodes": self.episodes,
            "observations": [o.as_dict() for o in self.observations],
            "route": self.route,
        }


# -- the channel --------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Finished:
    """Put on the channel when the planner's iteration ends (``error`` if it raised)."""

    error: Exception | None


async def _pump(episode: PlanningEpisode, channel: asyncio.Queue[CycleReport | _Finished]) -> None:
    """The planner task: run the episode's cycles, putting each report on the channel."""
    try:
        async for report in episode:
            channel.put_nowait(report)
    except Exception as exc:  # handed to the executive, which raises PlannerError
        channel.put_nowait(_Finished(exc))
        return
    channel.put_nowait(_Finished(None))


# -- the executive --------------------------------------------------------------------------


class Executive:
    """Runs one mission: plans with ``planner``, drives ``robot``, decides with ``strategy``.

    ``await executive.run()`` inside any running loop, virtual or wall clock, next to the
    application's other tasks; it returns the :class:`MissionResult`. ``seed`` and
    ``true_width`` are only recorded in the result. Use each executive for one :meth:`run`.

    Each robot call gets a deadline of ``call_timeout`` seconds (waiting for arrival gets the
    predicted travel time on top, observing ``t_obs``). How a mission ends, whatever happens
    (``outcome`` and ``cause`` of the result; the trace's last event, ``end``, has both)::

        situation                              what the executive does             outcome
        -------------------------------------  ----------------------------------  ---------
        a robot call raises or misses its      stop the robot; MotionError         fault
          deadline (the motion controller)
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
        a criterion, or pacexec, raises        stop; the exception propagates      fault

    "stop" sends ``robot.stop()`` and awaits it within ``call_timeout`` (:data:`HALT_TIMEOUT`
    if that is None); the trace records ``stop`` (with the reason: ``fault``, ``cancelled`` or
    ``error``) or, if the robot does not answer, ``stop-failed`` with the error. The planner's
    task is cancelled and awaited in every case, so no task of the mission outlives it.
    """

    def __init__(
        self,
        world: World,
        robot: Robot,
        planner: Planner,
        strategy: str | Strategy = "parallel",
        *,
        trace: Trace | None = None,
        call_timeout: float | None = 5.0,
        max_episodes: int = 1000,
        observe_retries: int = 2,
        observe_fallback: Fallback = "feasible",
        seed: int | None = None,
        true_width: float | None = None,
    ) -> None:
        if observe_retries < 0:
            raise ValueError(f"observe_retries must be >= 0; got {observe_retries}")
        if observe_fallback not in ("feasible", "stop"):
            raise ValueError(f"observe_fallback must be feasible or stop; got {observe_fallback!r}")
        self.world = world
        self.robot = robot
        self.planner = planner
        self.strategy = get_strategy(strategy)
        self.call_timeout = call_timeout
        self.max_episodes = max_episodes
        self.observe_retries = observe_retries
        self.observe_fallback: Fallback = observe_fallback
        self.seed = seed
        self.true_width = true_width
        self._base_trace = trace
        self._trace = trace
        self._loop: asyncio.AbstractEventLoop | None = None
        self._t0 = 0.0
        self._clock_name: Literal["virtual", "wall"] = "virtual"
        self._position = world.x0
        # bookkeeping
        self._segment: tuple[float, float, float] | None = None  # (t_start, x_start, eta)
        self._target: float | None = None
        self._moves: list[tuple[float, float]] = []  # moving intervals (t_start, t_end)
        self._planning: list[tuple[float, float]] = []  # planning intervals
        self._planning_since: float | None = None
        self._path: list[tuple[float, float]] = []
        self._distance = 0.0
        self._observation_time = 0.0
        self._observations: list[Observation] = []
        self._cycle_log: list[CycleRecord] = []
        self._episodes = 0
        self._route: Route | None = None
        self._result: MissionResult | None = None

    # -- public -----------------------------------------------------------------------------

    async def run(self) -> MissionResult:
        """Run the mission to its end (or fault); on cancellation stop, trace it, re-raise."""
        if self._loop is not None:
            raise RuntimeError("an Executive runs one mission; make a new one")
        self._loop = asyncio.get_running_loop()
        self._t0 = self._loop.time()
        self._clock_name = "virtual" if is_virtual(self._loop) else "wall"
        if self._base_trace is not None:
            self._trace = self._base_trace.with_clock(self._now)
        try:
            await self._mission()
        except asyncio.CancelledError as exc:
            try:
                await self._halt("cancelled")
            finally:
                self._finish("cancelled", str(exc) or "the mission was cancelled")
            raise
        except MissionError as exc:
            try:
                await self._halt("fault")
            finally:
                result = self._finish("fault", f"{type(exc).__name__}: {exc}")
            return result
        except Exception as exc:
            try:
                await self._halt("error")
            finally:
                self._finish("fault", f"internal error: {type(exc).__name__}: {exc}")
            raise
        return self._finish("normal", None)

    def partial(self) -> MissionResult:
        """The result so far (outcome ``cancelled`` unless the mission has finished)."""
        if self._result is not None:
            return self._result
        return self._build("cancelled", "the mission did not finish", self._now())

    # -- the mission --------------------------------------------------------------------------

    async def _mission(self) -> None:
        world = self.world
        self._position = await self._call("position", self.robot.position())
        self._path.append((0.0, self._position))
        self._event(
            "mission",
            strategy=self.strategy.name,
            clock=self._clock_name,
            seed=self.seed,
            true_width=self.true_width,
            x=self._position,
        )
        belief = world.prior
        while True:
            if self._episodes >= self.max_episodes:
                raise MissionError(f"no decision after {self.max_episodes} planning episodes")
            self._episodes += 1
            point = await self._plan(self._episodes, belief)
            await self._drive(point, reason="observe")
            try:
                belief, verdict = await self._observe(belief)
            except ObservationError as exc:
                if self.observe_fallback == "stop" or self._position >= world.x_star - EPS:
                    raise
                # The feasible plan: one exact observation at x*, nothing from the planner.
                self._event(
                    "fallback",
                    plan="feasible",
                    x=self._position,
                    target=world.x_star,
                    error=str(exc),
                )
                await self._drive(world.x_star, reason="fallback")
                belief, verdict = await self._observe(belief)
            if verdict == "passable":
                await self._pass_gate()
                return
            if verdict == "impassable":
                self._event("route", route="detour", reason="impassable")
                self._route = "detour"
                await self._drive(detour_destination(world), reason="detour")
                return

    async def _plan(self, number: int, belief: Belief) -> float:
        """One planning episode; returns the observation point chosen at commit."""
        now = self._now()
        self._planning_since = now
        x = await self._read_position()
        self._event("episode", episode=number, x=x, mu=belief.mu, sigma=belief.sigma)
        try:
            episode = self.planner.episode(x, belief, number=number)
        except Exception as exc:
            raise PlannerError(
                f"the planner raised {type(exc).__name__} starting episode {number}: {exc}"
            ) from exc
        channel: asyncio.Queue[CycleReport | _Finished] = asyncio.Queue()
        task = asyncio.create_task(_pump(episode, channel), name=f"pacexec-planner-{number}")
        last: CycleView | None = None
        try:
            while True:
                item = await channel.get()
                if isinstance(item, _Finished):
                    if item.error is not None:
                        raise PlannerError(
                            f"the planner raised {type(item.error).__name__}: {item.error}"
                        ) from item.error
                    if last is None:
                        raise PlannerError("the planner ended its episode without a report")
                    # Iteration ended without an "exhausted" report: nothing left to refine.
                    view = assess(last.report, await self._read_position(), self.world.v_max)
                    self._commit(view, Verdict(True, "exhausted"))
                    return view.observation_point
                x = await self._read_position()
                episode.robot_moved(x)
                view = assess(item, x, self.world.v_max)
                last = view
                verdict = self.strategy.commitment(view)
                target = None if verdict.commit else self.strategy.consistency(view)
                self._log_cycle(view, verdict, target)
                if verdict.commit:
                    self._commit(view, verdict)
                    return view.observation_point
                await self._head_for(target, reason="consistency")
        finally:
            # Stop refining: the task must have finished before the episode can be closed
            # (an async generator cannot be closed while it is suspended in a cycle).
            task.cancel()
            await asyncio.wait([task])
            await episode.aclose()
            self._planning.append((now, self._now()))
            self._planning_since = None

    def _log_cycle(self, view: CycleView, verdict: Verdict, target: float | None) -> None:
        report = view.report
        self._cycle_log.append(
            CycleRecord(
                episode=report.episode,
                cycle=report.cycle,
                time=self._now(),
                position=view.position,
                fss=report.fss,
                p_star=report.p_star,
                target=target,
                case=verdict.case,
            )
        )
        self._event(
            "cycle",
            episode=report.episode,
            cycle=report.cycle,
            x=view.position,
            origin=report.origin,
            fss=list(report.fss),
            p_star=report.p_star,
            min_c_new=report.min_c_new,
            c_fp_star=report.c_fp_star,
            fp_star_first=report.fp_star_first,
            c_exp=report.c_exp_next,
            cycle_time=report.cycle_time,
            exhausted=report.exhausted,
            target_min=view.target_min,
            d_all=view.d_all,
            d_to_min=view.d_to_min,
            penalty=view.penalty,
            case=verdict.case,
            commit=verdict.commit,
            target=target,
        )

    def _commit(self, view: CycleView, verdict: Verdict) -> None:
        report = view.report
        self._event(
            "commit",
            episode=report.episode,
            cycle=report.cycle,
            case=verdict.case,
            x=view.position,
            fp_star_first=report.fp_star_first,
            c_fp_star=report.c_fp_star,
            observe_at=view.observation_point,
        )

    async def _observe(self, belief: Belief) -> tuple[Belief, Classification]:
        world = self.world
        x = await self._read_position()
        z = await self._measure(x)
        s = float(vision_sigma(world, x))
        mu1, s1 = posterior(belief.mu, belief.sigma, z, s)
        new = Belief(float(mu1), float(s1))
        verdict = classify(world, new)
        self._observations.append(
            Observation(
                position=x,
                time=self._now(),
                measurement=float(z),
                classification=verdict,
                mu=new.mu,
                sigma=new.sigma,
            )
        )
        self._event(
            "observation", x=x, z=z, s=s, mu=new.mu, sigma=new.sigma, classification=verdict
        )
        return new, verdict

    async def _measure(self, x: float) -> float:
        """Observe where the robot stands (``x``), again after a failure; return the width z."""
        t_obs = self.world.t_obs
        deadline = None if self.call_timeout is None else t_obs + self.call_timeout
        tries = 1 + self.observe_retries
        attempt = 0
        while True:
            attempt += 1
            t_start = self._now()
            try:
                z = await self._call(
                    "observe", self.robot.observe(t_obs), deadline, ObservationError
                )
            except ObservationError as exc:
                self._event("observation-failed", x=x, attempt=attempt, tries=tries, error=str(exc))
                if attempt >= tries:
                    raise ObservationError(f"{exc} ({tries} tries at x={x:g})") from exc
                continue
            finally:
                self._observation_time += self._now() - t_start
            return z

    async def _halt(self, reason: str) -> None:
        """Stop the robot on the way out of an abnormal end, within a deadline; never raises."""
        timeout = HALT_TIMEOUT if self.call_timeout is None else self.call_timeout
        try:
            x = await self._call("stop", self.robot.stop(), timeout)
        except MissionError as exc:
            self._event("stop-failed", reason=reason, error=str(exc))
            return
        self._close_segment(x)
        self._position = x
        self._target = None
        self._event("stop", x=x, reason=reason)

    async def _pass_gate(self) -> None:
        world = self.world
        self._event("route", route="gate", reason="passable")
        self._route = "gate"
        destination = gate_destination(world)
        end = await self._drive(destination, reason="gate")
        if end < destination - EPS:
            # The robot believed "passable" but the gate stopped it: detour from here.
            self._event("blocked", x=end)
            self._event("route", route="detour", reason="blocked")
            self._route = "detour"
            await self._drive(detour_destination(world), reason="detour")

    # -- motion ------------------------------------------------------------------------------

    async def _head_for(self, target: float | None, *, reason: str) -> None:
        """Command the robot towards ``target`` (stand still for None) unless it already is."""
        if target == self._target:
            return
        x = await self._read_position()
        self._close_segment(x)
        if target is None:
            self._target = None
            x = await self._call("stop", self.robot.stop())
            self._event("stop", x=x, reason=reason)
            return
        self._target = target
        eta = await self._call("move_to", self.robot.move_to(target, self.world.v_max))
        now = self._now()
        self._segment = (now, x, max(eta - self._t0, now))
        self._event(
            "retarget",
            x=x,
            target=target,
            speed=self.world.v_max,
            eta=eta - self._t0,
            reason=reason,
        )

    async def _drive(self, target: float, *, reason: str) -> float:
        """Drive to ``target`` and wait for the move to end; return where it ended."""
        await self._head_for(target, reason=reason)
        if self._segment is not None:
            # The deadline of arriving is the predicted travel time plus the call deadline.
            travel = max(self._segment[2] - self._now(), 0.0)
            deadline = None if self.call_timeout is None else travel + self.call_timeout
            end = await self._call("arrived", self.robot.arrived(), deadline)
        else:
            end = await self._read_position()
        self._close_segment(end)
        self._target = None
        self._position = end
        self._event("arrival", x=end, target=target)
        return end

    def _close_segment(self, x: float) -> None:
        """Account for the move in progress (if any) as it stands at position ``x`` now."""
        if self._segment is None:
            return
        t_start, x_start, eta = self._segment
        t_end = min(max(eta, t_start), self._now())
        self._segment = None
        if t_end > t_start or x != x_start:
            self._moves.append((t_start, t_end))
            self._distance += abs(x - x_start)
            if self._path[-1] != (t_start, x_start):
                self._path.append((t_start, x_start))
            self._path.append((t_end, x))

    async def _read_position(self) -> float:
        self._position = await self._call("position", self.robot.position())
        return self._position

    async def _call(
        self,
        what: str,
        awaitable: Awaitable[T],
        deadline: float | None = None,
        error: type[MissionError] = MotionError,
    ) -> T:
        """Await a robot call within its deadline; failures become ``error``."""
        timeout = self.call_timeout if deadline is None else deadline
        try:
            async with asyncio.timeout(timeout):
                return await awaitable
        except TimeoutError as exc:
            raise error(f"robot.{what}() did not answer within {timeout:g} s") from exc
        except MissionError:
            raise
        except Exception as exc:
            raise error(f"robot.{what}() raised {type(exc).__name__}: {exc}") from exc

    # -- time and results ------------------------------------------------------------------

    def _now(self) -> float:
        return 0.0 if self._loop is None else self._loop.time() - self._t0

    def _event(self, name: str, **fields: Any) -> None:
        if self._trace is not None:
            self._trace.event(name, **fields)

    def _finish(self, outcome: Outcome, cause: str | None) -> MissionResult:
        now = self._now()
        if self._segment is not None:
            self._close_segment(self._position)
        result = self._build(outcome, cause, now)
        self._result = result
        self._event("end", **{k: v for k, v in result.summary().items() if k != "observations"})
        return result

    def _build(self, outcome: Outcome, cause: str | None, now: float) -> MissionResult:
        moves = list(self._moves)
        planning = list(self._planning)
        if self._planning_since is not None:
            planning.append((self._planning_since, now))
        motion = sum(b - a for a, b in moves)
        planning_time = sum(b - a for a, b in planning)
        overlap = sum(max(min(b, d) - max(a, c), 0.0) for a, b in planning for c, d in moves)
        path = list(self._path)
        if not path or path[-1][0] < now:
            path.append((now, self._position))
        return MissionResult(
            strategy=self.strategy.name,
            clock=self._clock_name,
            seed=self.seed,
            true_width=self.true_width,
            outcome=outcome,
            cause=cause,
            mission_time=now,
            planning_time=planning_time,
            idle_time=planning_time - overlap,
            motion_time=motion,
            observation_time=self._observation_time,
            distance=self._distance,
            position=self._position,
            cycles=len(self._cycle_log),
            episodes=self._episodes,
            observations=tuple(self._observations),
            route=self._route,
            path=tuple(path),
            cycle_log=tuple(self._cycle_log),
        )


# -- simulated missions from scenarios ------------------------------------------------------

PlannerFactory = Callable[[World, Timing, "Scenario"], Planner]
"""Makes the planner of a mission from its world, planner timing and scenario."""


def anytime_planner(world: World, timing: Timing, scenario: Scenario) -> Planner:
    """The default planner factory: pacexec's :class:`~pacexec.AnytimePlanner`."""
    # The planner and its predictor are heavy; load them on use.
    from .._planning.planner import AnytimePlanner  # noqa: PLC0415
    from .._planning.predictor import DataSet, KnnPredictor  # noqa: PLC0415

    settings = scenario.planner
    predictor = None if settings.data is None else KnnPredictor(DataSet.load(settings.data))
    planner: Planner = AnytimePlanner(
        world, predictor, timing=timing, factor=settings.factor, min_reach=settings.min_reach
    )
    return planner


class Mission:
    """A simulated mission built from a scenario: a :class:`SimulatedRobot`, a planner, an
    :class:`Executive`.

    ``seed`` and ``true_width`` override the scenario's; without a true width (in either) the
    width is sampled from the prior with the seed (:meth:`Scenario.random_streams`). ``planner``
    replaces the factory of the planner (tests pass a scripted one). The scenario's ``faults:``
    wrap the robot in a :class:`~pacexec.FaultyRobot` (seeded by the plan's seed, else the
    mission's); :attr:`robot` stays the simulated robot itself.
    """

    def __init__(
        self,
        scenario: Scenario,
        *,
        strategy: str | Strategy | None = None,
        seed: int | None = None,
        true_width: float | None = None,
        trace: Trace | None = None,
        planner: PlannerFactory | None = None,
    ) -> None:
        self.scenario = scenario.with_overrides(seed=seed, true_width=true_width)
        self.strategy = get_strategy(self.scenario.strategy if strategy is None else strategy)
        world = self.scenario.world
        width, self.width_sampled, noise = self.scenario.random_streams()
        self.true_width = width
        self.robot = SimulatedRobot(world, true_width=width, rng=noise)
        faults = self.scenario.faults
        robot: Robot = self.robot
        if faults.rules:
            robot = FaultyRobot(self.robot, faults, seed=self.scenario.seed)
        timing = self.strategy.planner_timing or self.scenario.planner.timing
        self.planner = (planner or anytime_planner)(world, timing, self.scenario)
        settings = self.scenario.executive
        self.executive = Executive(
            world,
            robot,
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

    async def run(self) -> MissionResult:
        """Run the mission on the running loop."""
        return await self.executive.run()

    def partial(self) -> MissionResult:
        """The result so far (for an interrupted run)."""
        return self.executive.partial()


async def run_mission(
    scenario: Scenario,
    *,
    strategy: str | Strategy | None = None,
    seed: int | None = None,
    true_width: float | None = None,
    trace: Trace | None = None,
    planner: PlannerFactory | None = None,
) -> MissionResult:
    """Run one simulated mission of ``scenario`` on the running loop."""
    mission = Mission(
        scenario, strategy=strategy, seed=seed, true_width=true_width, trace=trace, planner=planner
    )
    return await mission.run()


def run_mission_sync(
    scenario: Scenario,
    *,
    strategy: str | Strategy | None = None,
    clock: Literal["virtual", "wall"] | None = None,
    seed: int | None = None,
    true_width: float | None = None,
    trace: Trace | None = None,
    planner: PlannerFactory | None = None,
) -> MissionResult:
    """Run one simulated mission of ``scenario`` on its own loop (``clock``: the scenario's)."""
    mission = Mission(
        scenario, strategy=strategy, seed=seed, true_width=true_width, trace=trace, planner=planner
    )
    return run(mission.run(), clock=scenario.clock if clock is None else clock)
