"""The mission's books: where the robot went, when it moved, planned and looked, and the result.

All times are mission times [s] from the running loop, and every second of a mission is in
exactly one of four terms::

    mission_time = motion_time + observation_time + idle_time + waiting_time

- ``motion_time``: a move was in progress (also while a robot call redirecting it was pending:
  the robot drives on meanwhile);
- ``observation_time``: the robot stood observing, failed tries included;
- ``idle_time``: the robot stood, neither moving nor observing, while planning ran
  (``planning_time``: from the start of each episode to its commit, plus the time a
  preparation ran while FP* was executed (docs/model.md, section 7), minus the part of it spent
  moving or observing: the planning hidden behind acting);
- ``waiting_time``: the robot stood doing none of these: waiting for a robot call that answered
  late, for a stop, for a retry. Zero in a mission without faults on the virtual clock; the
  time injected faults cost while the robot stood shows up here (and in observation time).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Generic, Literal

from .._model.space import Point, WorldModel
from .dithering import measure_dithering
from .results import CycleRecord, MissionResult, Observation, Outcome, Route, RouteReason

__all__ = ["Ledger", "Move"]

Interval = tuple[float, float]

#: A waiting time smaller than this [s] is float rounding of the other terms, not time.
_EPSILON = 1e-9


@dataclass(frozen=True, slots=True)
class Move(Generic[Point]):
    """A move in progress: when and where it began, and its predicted end (mission time)."""

    t_start: float
    x_start: Point
    eta: float
    target: Point | None = None
    """Where the move heads (None: unknown; the robot is then taken to stay at ``x_start``)."""

    def position_at(self, t: float, world: WorldModel[Point]) -> Point:
        """Where the move has taken the robot at mission time ``t`` (constant speed to ``eta``
        along ``world``'s shortest path)."""
        if self.target is None or t <= self.t_start:
            return self.x_start
        if t >= self.eta:
            return self.target
        return world.along(self.x_start, self.target, t - self.t_start, self.eta - self.t_start)


@dataclass(slots=True)
class Ledger(Generic[Point]):
    """What the executive has recorded of one mission so far (points of ``world``)."""

    world: WorldModel[Point]
    position: Point
    move: Move[Point] | None = None
    moves: list[Interval] = field(default_factory=list)
    planning: list[Interval] = field(default_factory=list)
    planning_since: float | None = None
    path: list[tuple[float, Point]] = field(default_factory=list)
    distance: float = 0.0
    observation_time: float = 0.0
    looks: list[Interval] = field(default_factory=list)
    """When the robot observed (failed tries included)."""
    observations: list[Observation[Point]] = field(default_factory=list)
    cycle_log: list[CycleRecord[Point]] = field(default_factory=list)
    episodes: int = 0
    route: Route | None = None
    route_reason: RouteReason | None = None

    def start(self, position: Point) -> None:
        self.position = position
        self.path.append((0.0, position))

    def begin_planning(self, now: float) -> None:
        self.planning_since = now

    def end_planning(self, began: float, now: float) -> None:
        self.planning.append((began, now))
        self.planning_since = None

    def observed(self, began: float, now: float) -> None:
        """Book an observation (or a failed try) from ``began`` to ``now``."""
        self.observation_time += now - began
        self.looks.append((began, now))

    def redirect(self, x: Point, t_read: float, now: float) -> Point:
        """Close the move in progress for a new one commanded at ``now``; return its position.

        ``x`` is the robot's position read at ``t_read``, before the command was sent. A command
        that took time to answer left the old move running meanwhile: it is booked up to
        ``now`` (or its end), and the robot taken to be as far along it as it had got.
        """
        move = self.move
        if move is None or now <= t_read:
            self.close_move(x, now)
            return x
        along = Move(t_read, x, max(move.eta, t_read), move.target).position_at(now, self.world)
        self.close_move(along, now)
        return along

    def close_move(self, x: Point, now: float) -> None:
        """Account for the move in progress (if any) as it stands at position ``x`` now."""
        move = self.move
        if move is None:
            return
        t_end = min(max(move.eta, move.t_start), now)
        self.move = None
        if t_end > move.t_start or x != move.x_start:
            self.moves.append((move.t_start, t_end))
            self.distance += self.world.distance(move.x_start, x)
            if self.path[-1] != (move.t_start, move.x_start):
                self.path.append((move.t_start, move.x_start))
            self.path.append((t_end, x))

    def result(
        self,
        *,
        strategy: str,
        consistency: str | None = None,
        clock: Literal["virtual", "wall"],
        seed: int | None,
        true_width: float | None,
        outcome: Outcome,
        cause: str | None,
        now: float,
    ) -> MissionResult[Point]:
        """The result as the books stand at mission time ``now``."""
        planning = list(self.planning)
        if self.planning_since is not None:
            planning.append((self.planning_since, now))
        motion = sum(b - a for a, b in self.moves)
        planning_time = sum(b - a for a, b in planning)
        # idle: planning while the robot neither moves nor observes (the two never overlap)
        busy = self.moves + self.looks
        hidden = sum(max(min(b, d) - max(a, c), 0.0) for a, b in planning for c, d in busy)
        idle = planning_time - hidden
        # The rest of the mission: standing, neither planning nor observing (see the module).
        waiting = now - motion - self.observation_time - idle
        waiting = 0.0 if abs(waiting) < _EPSILON else waiting
        path = list(self.path)
        if not path or path[-1][0] < now:
            path.append((now, self.position))
        dithering = measure_dithering(
            self.world, path, [a for a, _ in self.looks], [o.position for o in self.observations]
        )
        return MissionResult(
            strategy=strategy,
            consistency=consistency,
            clock=clock,
            seed=seed,
            true_width=true_width,
            outcome=outcome,
            cause=cause,
            mission_time=now,
            planning_time=planning_time,
            idle_time=idle,
            motion_time=motion,
            observation_time=self.observation_time,
            waiting_time=waiting,
            distance=self.distance,
            position=self.position,
            cycles=len(self.cycle_log),
            episodes=self.episodes,
            observations=tuple(self.observations),
            route=self.route,
            route_reason=self.route_reason,
            heading_reversals=dithering.heading_reversals,
            search_path=dithering.search_path,
            search_shortest=dithering.search_shortest,
            path=tuple(path),
            cycle_log=tuple(self.cycle_log),
        )
