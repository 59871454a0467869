"""A 2-D robot simulated by IR-SIM: differential drive, acceleration limits, collisions.

:class:`IRSimRobot` speaks the same :class:`~pacexec.Robot` protocol as the ideal
:class:`~pacexec.MapRobot` and follows the same shortest-path polylines of its
:class:`~pacexec._model.map2d.world.MapWorld`, but drives them as a real base does: it turns in
place, speeds up and brakes within its limits and steers along the line with the
:class:`~.follower.PathFollower`, while IR-SIM integrates its motion and checks it against the
walls and obstacles. It needs the ``sim`` extra (``pip install 'pacexec[sim]'``).

Time is the running loop's: while a move is under way a task steps the simulation every
``limits.dt`` seconds (20 Hz by default), ``await asyncio.sleep(dt)`` between steps, so on the
virtual clock a mission on IR-SIM is as deterministic as one on the ideal robot.
"""

from __future__ import annotations

import asyncio
import math

import numpy as np

from .._errors import MotionError, ObservationError
from .._model.map2d.world import XY, MapWorld, ThroughGate
from .follower import DriveLimits, FloatArray, PathFollower, predict_duration
from .irsim_body import IRSimBody

__all__ = ["IRSimRobot"]

#: How much narrower than the map's ``robot_width`` the simulated body is on each side [m].
CLEARANCE = 0.05


class IRSimRobot:
    """The robot of IR-SIM on a map (see the module's docstring).

    Its body is a disc of diameter ``world.robot_width - 2 clearance``: the map's free space
    keeps the path's centre ``robot_width / 2`` from every obstacle, so the follower may stray
    ``clearance`` from the line before it touches one. It starts at the map's start (or
    ``position``), facing ``heading`` [rad].

    - :meth:`position` answers the point of the path the robot stands for: its projection on
      the polyline it follows (within millimetres of its pose, :attr:`max_cross_track`), so the
      executive computes on the map's free space; at the end of a move, the very target it was
      given (a :class:`~.ThroughGate` included), as :class:`~pacexec.MapRobot` does.
    - :meth:`move_to` starts a new polyline from there and returns the follower's estimate of
      the arrival (:func:`~.follower.predict_duration`). A robot under way keeps its speed into
      a new path it can drive into: one that starts within ``turn_in_place`` of its heading,
      whose turn would swing it out by at most half its clearance, and whose first standing
      point lies beyond its braking distance. Any other redirect first brakes to rest **along
      the path it is on** (its braking distance at the follower's margin,
      ``v^2 / 2 a_brake``, 0.31 m at 0.5 m/s, or less where that path ends sooner), then turns
      in place and follows a new shortest path from where it stands. Braking on the new path
      instead carried the robot up to 0.2 m past a near target, beyond the body's clearance
      (benchmarks/RESULTS.md, "The ideal robot against IR-SIM's differential drive"). The
      estimate covers both parts. A gate the robot is too wide for ends the move at the gate's
      entry.
    - :meth:`stop` brakes straight on at the drive's limits and answers once the robot stands
      (within ``v / a_max`` seconds).
    - A collision stops the robot (IR-SIM's ``stop`` mode) and fails every later call with
      :class:`~pacexec.MotionError`, which ends the mission in a fault.

    Looks are :class:`~pacexec.MapRobot`'s: ``z = w + e``, ``e ~ N(0, s_j(q)^2)`` from ``rng``.
    :attr:`breakdown` splits the robot's extra seconds over the ideal robot's
    ``path length / speed`` into turning in place, speeding up and braking, and the rest of the
    path following.
    """

    def __init__(
        self,
        world: MapWorld,
        *,
        true_width: float,
        rng: np.random.Generator,
        limits: DriveLimits | None = None,
        clearance: float = CLEARANCE,
        position: XY | None = None,
        heading: float = 0.0,
    ) -> None:
        self._world = world
        self._true_width = float(true_width)
        self._rng = rng
        self.limits = DriveLimits() if limits is None else limits
        start = world.start_point() if position is None else position
        self._clearance = float(clearance)
        radius = world.robot_width / 2.0 - clearance
        if not radius > 0.0:
            raise ValueError(f"clearance {clearance!r} leaves no body of width {world.robot_width}")
        self.body = IRSimBody(
            world.map2d.spec,
            radius=radius,
            pose=(start[0], start[1], heading),
            limits=self.limits,
        )
        self._here: XY = start
        self._end: XY = start
        self._follower: PathFollower | None = None
        self._then: XY | None = None
        """Where to go once the follower has braked to rest on its old path (a sharp
        redirect), or None."""
        self._cruise = 0.0
        self._arrival: asyncio.Future[XY] | None = None
        self._driver: asyncio.Task[None] | None = None
        self._observing = False
        self._fault: MotionError | None = None
        self.max_cross_track = 0.0
        """The largest distance [m] seen between the robot's pose and its path."""
        self.distance = 0.0
        """Metres of path driven (progress along the polylines)."""
        self.moving_time = 0.0
        """Seconds the simulation stepped."""
        self.breakdown = {"turning": 0.0, "acceleration": 0.0, "following": 0.0}
        """Seconds beyond the ideal robot's ``metres / speed``, by cause."""

    @property
    def world(self) -> MapWorld:
        """The map the robot drives on."""
        return self._world

    # -- the Robot protocol --------------------------------------------------------------------

    async def position(self) -> XY:
        self._check()
        return self._here

    async def move_to(self, target: XY, speed: float) -> float:
        if not 0.0 < speed < math.inf:
            raise ValueError(f"speed must be positive and finite; got {speed!r}")
        value = self._world.as_point(target)
        if value is None:
            raise ValueError(f"expected a point (x, y) of finite floats; got {target!r}")
        if self._observing:
            raise RuntimeError("move_to() while observing")
        self._check()
        world = self._world
        blocked = isinstance(value, ThroughGate) and self._true_width <= world.robot_width
        end = world.exact_point() if blocked else value
        self._end = end
        self._cruise = self.limits.cruise(float(speed), world.v_max)
        now = asyncio.get_running_loop().time()
        _, _, theta = self.body.pose
        v, _ = self.body.velocity
        self._then = None
        onward = PathFollower(world.path(self._here, end), self._cruise, self.limits)
        braking = self._braking_path(onward, theta, v)
        if braking is not None:
            # it cannot drive into the new path at speed: brake to rest along the old path,
            # then take a new shortest path from there
            slowing = min(abs(v), self._cruise)
            follower = PathFollower(braking, slowing, self.limits)
            from_rest = world.path(_pair(braking[-1]), end)
            travel = predict_duration(braking, theta, v, slowing, self.limits)
            travel += predict_duration(from_rest, _heading_at_end(braking, theta), 0.0,
                                       self._cruise, self.limits)  # fmt: skip
            self._follower, self._then = follower, end
            self._start_driving()
            return now + travel
        follower = self._follower = onward
        eta = now + predict_duration(onward.polyline, theta, v, self._cruise, self.limits)
        if follower.length == 0.0 and self.body.velocity == (0.0, 0.0):
            self._finish()
            return now
        self._start_driving()
        return eta

    async def stop(self) -> XY:
        self._check()
        if self._follower is None:
            return self._here
        self._then = None
        self._follower.brake()
        self._end = self._here
        self._start_driving()
        return await self.arrived()

    async def arrived(self) -> XY:
        self._check()
        if self._arrival is None or self._arrival.done():
            return self._here
        # shield: a caller's deadline must not cancel the future other waiters share.
        return await asyncio.shield(self._arrival)

    async def observe(self, duration: float) -> float:
        if not 0.0 <= duration < math.inf:
            raise ValueError(f"duration must be finite and >= 0; got {duration!r}")
        self._check()
        if self._follower is not None:
            raise ObservationError(
                f"observe() while moving: at {self._here} heading for {self._end}"
            )
        here = self._here
        self._observing = True
        try:
            await asyncio.sleep(duration)
        finally:
            self._observing = False
        s = self._world.noise(here)
        e = float(self._rng.standard_normal())  # always drawn: the stream stays the same
        if not math.isfinite(s):
            raise ObservationError(f"the gate is not in sight from {here}")
        return self._true_width + s * e

    # -- driving -------------------------------------------------------------------------------

    def _check(self) -> None:
        if self._fault is not None:
            raise self._fault

    def _start_driving(self) -> None:
        loop = asyncio.get_running_loop()
        if self._arrival is None or self._arrival.done():
            self._arrival = loop.create_future()
            self._arrival.add_done_callback(_retrieve)
        if self._driver is None or self._driver.done():
            self._driver = loop.create_task(self._drive(), name="irsim-robot")

    async def _drive(self) -> None:
        """Step the simulation every ``dt`` until the move in progress has ended."""
        dt = self.limits.dt
        while self._follower is not None:
            follower = self._follower
            x, y, theta = self.body.pose
            v, omega = self.body.velocity
            command = follower.command(x, y, theta, v, omega)
            if command.phase == "rest" and self._then is not None:
                # braked to rest on the old path: on to the target from here
                self._follower = PathFollower(
                    self._world.path(self._here, self._then), self._cruise, self.limits
                )
                self._then = None
                continue
            if command.phase == "rest":
                self._finish()
                return
            before = follower.progress
            await asyncio.sleep(dt)
            self.body.step(command.v, command.omega)
            hit = self.body.collision()
            if hit is not None:
                self._fail(hit)
                return
            current = self._following()  # a stop or a redirect may have come meanwhile
            if current is None:
                return
            if current is not follower:  # redirected while the step ran: its path starts at
                before = 0.0  # where this step began, so the step counts on it
            x, y, _ = self.body.pose
            current.locate(x, y)
            self._account(command.phase, current.progress - before, dt)
            self._here = current.here()
            self.max_cross_track = max(
                self.max_cross_track, math.hypot(x - self._here[0], y - self._here[1])
            )

    def _following(self) -> PathFollower | None:
        return self._follower

    def _braking_path(self, onward: PathFollower, theta: float, v: float) -> FloatArray | None:
        """The stretch of the path under way on which the robot brakes to rest before it takes
        the new path ``onward`` when it cannot drive into it at speed: one that starts more
        sharply than ``turn_in_place`` from its heading, or so sharply that turning onto it at
        speed would swing the robot out by more than half its clearance, or whose first
        standing point (a sharp vertex, its end) lies within the braking distance. None when
        the robot stands or can drive on (the module's move_to)."""
        follower = self._follower
        if follower is None or follower.braked or abs(v) <= 1e-9:
            return None
        heading = onward.first_heading
        if heading is not None:
            turn = abs(math.remainder(heading - theta, 2.0 * math.pi))
            # turning onto it at omega_max, the robot swings out by r (1 - cos turn), r = v /
            # omega_max: half the clearance at most (pure pursuit lags a little beyond that)
            swing = abs(v) / self.limits.omega_max * (1.0 - math.cos(turn))
            gentle = turn <= self.limits.turn_in_place and swing <= 0.5 * self._clearance
            # the simulator's own limit, not the follower's margin: within it the robot stops
            if gentle and onward.first_stand >= v * v / (2.0 * self.limits.a_max):
                return None
        return follower.ahead(v * v / (2.0 * self.limits.a_max * self.limits.brake))

    def _account(self, phase: str, progress: float, dt: float) -> None:
        self.moving_time += dt
        self.distance += progress
        extra = dt - progress / self._cruise
        if phase in ("turn", "brake"):
            cause = "turning" if phase == "turn" else "acceleration"
        else:
            v, _ = self.body.velocity
            cause = "acceleration" if v < self._cruise - 1e-9 else "following"
        self.breakdown[cause] += extra

    def _finish(self) -> None:
        follower = self._follower
        self._follower = None
        if follower is not None and not follower.braked:
            self._here = self._end  # the very target, as the ideal robot's
            rest = follower.shortfall  # within the tolerance: booked as driven
            self.distance += rest
            self.breakdown["following"] -= rest / self._cruise
        if self._arrival is not None and not self._arrival.done():
            self._arrival.set_result(self._here)

    def _fail(self, hit: str) -> None:
        x, y, theta = self.body.pose
        self._fault = MotionError(
            f"the IR-SIM robot collided with {hit} at ({x:.3f}, {y:.3f}), heading "
            f"{math.degrees(theta):.0f} degrees, on its way to {self._end}"
        )
        self._follower = None
        if self._arrival is not None and not self._arrival.done():
            self._arrival.set_exception(self._fault)


def _pair(point: FloatArray) -> XY:
    return (float(point[0]), float(point[1]))


def _heading_at_end(polyline: FloatArray, heading: float) -> float:
    """The heading [rad] of the last segment of ``polyline`` (``heading`` when it has none)."""
    if len(polyline) < 2:
        return heading
    dx, dy = polyline[-1] - polyline[-2]
    return math.atan2(dy, dx)


def _retrieve(future: asyncio.Future[XY]) -> None:
    """Mark a failed arrival's exception as seen (the calls raise it themselves)."""
    if not future.cancelled():
        future.exception()
