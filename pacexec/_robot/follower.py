"""A differential-drive robot's path follower: turn in place, then drive along the polyline.

The controller :class:`~.irsim_robot.IRSimRobot` steers IR-SIM's robot with, kept apart from
the simulator so that it is plain numpy and testable alone. Every ``dt`` it reads the pose
``(x, y, theta)`` and the speed ``v`` and answers a velocity command ``(v, omega)``:

- **where it is**: the robot's progress is the projection of its position on the current
  segment of the polyline; a segment is done when the projection reaches its end.
- **heading**: pure pursuit. The reference is the direction to the point ``lookahead`` metres
  further along the path (never past the next place the robot must stand), and
  ``omega = max(k_heading |error|, 2 v sin|error| / lookahead)`` towards it, bounded by
  ``omega_max`` and by ``sqrt(2 alpha_brake |error|)`` so the turn stops on the heading.
- **turning in place**: with a heading error above ``turn_in_place`` the robot stands and
  turns (``v = 0``); at a vertex whose turn is that sharp, it comes to rest before turning.
  Gentler bends it drives through at speed: a map's shortest paths bend round obstacles on
  arcs of radius ``robot_width / 2``, which pure pursuit follows within a few centimetres
  (the simulated body's clearance covers it).
- **speed**: ``v = min(v_cmd, sqrt(2 a_brake d), d / dt, omega_max lookahead / (2 sin|error|))``
  with ``d`` the distance along the path to the next place it must stand (a sharp vertex, the
  end), so it brakes in time at ``a_brake`` below the drive's ``a_max`` (the simulator clips
  every command to what its acceleration limits allow in one step), and slows where the
  pursuit's arc would need more than ``omega_max``.

:func:`predict_duration` is the follower's own estimate of how long a polyline takes
(trapezoidal speed profiles between standing points, a trapezoidal turn at each), the basis of
the arrival time the robot promises the executive.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["DriveLimits", "PathFollower", "predict_duration"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class DriveLimits:
    """The drive's limits and the follower's gains (SI units; a small indoor robot's)."""

    v_max: float | None = None
    """Top speed [m/s]; None: the map's ``v_max`` (what the executive commands)."""
    a_max: float = 0.5
    """Linear acceleration limit [m/s^2] of the drive (IR-SIM's ``acce``)."""
    omega_max: float = 1.5
    """Turn rate limit [rad/s]."""
    alpha_max: float = 3.0
    """Angular acceleration limit [rad/s^2]."""
    dt: float = 0.05
    """The control period and the simulator's step [s] (20 Hz)."""
    brake: float = 0.8
    """The follower plans its braking at this fraction of the limits (a margin for the
    simulator's step-wise clipping)."""
    turn_in_place: float = 0.6
    """Heading error [rad] (34 degrees) above which the robot stands to turn."""
    k_heading: float = 3.0
    """Heading gain [1/s]."""
    lookahead: float = 0.25
    """Pure pursuit's look-ahead distance [m] along the path."""
    tolerance: float = 0.01
    """How close to the end of the path [m] counts as there."""

    def cruise(self, speed: float, map_v_max: float) -> float:
        """The speed the robot drives at when commanded ``speed``."""
        top = map_v_max if self.v_max is None else self.v_max
        return min(speed, top)


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def _turns(polyline: FloatArray) -> FloatArray:
    """The turn [rad] at each inner vertex of ``polyline`` (k - 2 of them)."""
    d = np.diff(polyline, axis=0)
    heading = np.arctan2(d[:, 1], d[:, 0])
    return np.abs((np.diff(heading) + math.pi) % (2.0 * math.pi) - math.pi)


def _clean(polyline: FloatArray) -> FloatArray:
    """``polyline`` without repeated points (at least its first point)."""
    pts = np.asarray(polyline, dtype=np.float64).reshape(-1, 2)
    keep = np.ones(len(pts), dtype=bool)
    keep[1:] = np.hypot(*np.diff(pts, axis=0).T) > 1e-9
    return pts[keep]


def _profile(length: float, top: float, accel: float, decel: float, v0: float = 0.0) -> float:
    """Seconds to drive ``length`` from speed ``v0`` to rest, at most ``top`` (trapezoid)."""
    if length <= 0.0:
        return v0 / decel
    v0 = min(v0, top)
    d_up = (top * top - v0 * v0) / (2.0 * accel)
    d_down = top * top / (2.0 * decel)
    if d_up + d_down <= length:
        return (top - v0) / accel + top / decel + (length - d_up - d_down) / top
    peak = math.sqrt(
        (length + v0 * v0 / (2.0 * accel)) / (1.0 / (2.0 * accel) + 1.0 / (2.0 * decel))
    )
    return max(peak - v0, 0.0) / accel + peak / decel


def predict_duration(
    polyline: FloatArray, heading: float, speed: float, cruise: float, limits: DriveLimits
) -> float:
    """The follower's estimate [s] of the time to drive ``polyline`` from ``heading`` [rad]
    and ``speed`` [m/s] at ``cruise`` [m/s] to rest at its end."""
    pts = _clean(polyline)
    decel = limits.a_max * limits.brake
    alpha = limits.alpha_max * limits.brake
    if len(pts) < 2:
        return abs(speed) / decel
    d = np.diff(pts, axis=0)
    lengths = np.hypot(d[:, 0], d[:, 1])
    first = math.atan2(d[0, 1], d[0, 0])
    total = 0.0
    v0 = abs(speed)
    start_turn = abs(_wrap(first - heading))
    if start_turn > limits.turn_in_place:
        total += v0 / decel + _profile(start_turn, limits.omega_max, limits.alpha_max, alpha)
        v0 = 0.0
    stretch = float(lengths[0])
    for turn, length in zip(_turns(pts), lengths[1:], strict=True):
        if turn > limits.turn_in_place:
            total += _profile(stretch, cruise, limits.a_max, decel, v0)
            total += _profile(float(turn), limits.omega_max, limits.alpha_max, alpha)
            stretch, v0 = 0.0, 0.0
        stretch += float(length)
    return total + _profile(stretch, cruise, limits.a_max, decel, v0)


@dataclass
class Command:
    """One step's velocity command and what the follower was doing."""

    v: float
    omega: float
    phase: str
    """``turn`` (standing, turning), ``drive``, ``brake`` (stopping) or ``rest``."""


class PathFollower:
    """Follows one polyline to rest at its end (see the module's docstring).

    ``progress`` is the metres along the polyline up to the robot's projection on it, and
    :meth:`here` that projection: the point of the path the robot stands for.
    """

    def __init__(self, polyline: FloatArray, cruise: float, limits: DriveLimits) -> None:
        self._pts = _clean(polyline)
        self._limits = limits
        self._cruise = float(cruise)
        d = np.diff(self._pts, axis=0)
        self._lengths = np.hypot(d[:, 0], d[:, 1]) if len(d) else np.zeros(0)
        self._ends = np.cumsum(self._lengths)
        self._length = float(self._ends[-1]) if len(d) else 0.0
        self._heading = np.arctan2(d[:, 1], d[:, 0]) if len(d) else np.zeros(0)
        sharp = _turns(self._pts) > limits.turn_in_place if len(d) > 1 else np.zeros(0, bool)
        # The path metre of each place the robot must stand: the sharp vertices, the end.
        self._stands = np.append(self._ends[:-1][sharp], self._length)
        self._segment = 0
        self._t = 0.0  # metres along the current segment
        self._braking = False
        self.braked = False
        """Whether :meth:`brake` stopped the robot short of the end."""
        self.shortfall = 0.0
        """Metres short of the end where the robot came to rest (within the tolerance)."""
        self.done = False
        """Whether the robot has come to rest at the end (or where :meth:`brake` stopped it)."""

    @property
    def polyline(self) -> FloatArray:
        return self._pts

    @property
    def length(self) -> float:
        return self._length

    @property
    def first_heading(self) -> float | None:
        """The heading [rad] of the path's first segment (None: the path is a point)."""
        return float(self._heading[0]) if len(self._heading) else None

    @property
    def first_stand(self) -> float:
        """The metres along the path to the first place the robot must stand (a sharp vertex,
        else the end)."""
        return float(self._stands[0]) if len(self._stands) else 0.0

    @property
    def progress(self) -> float:
        if len(self._lengths) == 0:
            return 0.0
        if self.done and not self.braked:
            return self._length
        before = float(self._ends[self._segment - 1]) if self._segment > 0 else 0.0
        return before + self._t

    def here(self) -> tuple[float, float]:
        """The point of the path at :attr:`progress`."""
        if len(self._lengths) == 0:
            x, y = self._pts[0]
            return float(x), float(y)
        if self.done and not self.braked:
            x, y = self._pts[-1]
            return float(x), float(y)
        a = self._pts[self._segment]
        u = (self._pts[self._segment + 1] - a) / self._lengths[self._segment]
        x, y = a + u * self._t
        return float(x), float(y)

    def ahead(self, distance: float) -> FloatArray:
        """The polyline from :meth:`here` to ``distance`` metres further along the path (to
        its end at most): where the robot can brake to rest without leaving the path."""
        if len(self._lengths) == 0 or (self.done and not self.braked):
            return self._pts[-1:].copy()
        progress = self.progress
        end = min(progress + max(distance, 0.0), self._length)
        inner = (self._ends[:-1] > progress + 1e-9) & (self._ends[:-1] < end - 1e-9)
        points = [self.here(), *map(tuple, self._pts[1:-1][inner]), self._at(end)]
        return _clean(np.asarray(points, dtype=np.float64))

    def brake(self) -> None:
        """Come to rest where the robot is, on the path (a stop)."""
        self._braking = True
        self.braked = True
        self.done = False

    def locate(self, x: float, y: float) -> None:
        """Update :attr:`progress` from the robot's position."""
        if len(self._lengths):
            self._locate(x, y)

    def command(self, x: float, y: float, theta: float, v: float, omega: float) -> Command:
        """The command for the next step from the pose and velocity now."""
        lim = self._limits
        if self.done:
            return Command(0.0, 0.0, "rest")
        if len(self._lengths) == 0:
            return self._to_rest(v, omega)
        self._locate(x, y)
        progress = self.progress
        remaining = self._length - progress
        last = self._segment == len(self._lengths) - 1
        if self._braking or (last and remaining <= lim.tolerance):
            return self._to_rest(v, omega)
        next_stand = int(np.searchsorted(self._stands, progress + 1e-9))
        stand = float(self._stands[min(next_stand, len(self._stands) - 1)])
        cx, cy = self._at(min(progress + lim.lookahead, stand))
        if math.hypot(cx - x, cy - y) < 1e-6:  # on the carrot: hold the segment's heading
            theta_ref = float(self._heading[self._segment])
        else:
            theta_ref = math.atan2(cy - y, cx - x)
        error = _wrap(theta_ref - theta)
        alpha = lim.alpha_max * lim.brake
        pursuit = 2.0 * abs(v) * abs(math.sin(error)) / lim.lookahead
        turn = min(
            lim.omega_max,
            max(lim.k_heading * abs(error), pursuit),
            math.sqrt(2.0 * alpha * abs(error)),
        )
        omega_cmd = math.copysign(turn, error)
        if abs(error) > lim.turn_in_place:
            return Command(0.0, omega_cmd, "turn")
        d = max(stand - progress, 0.0)
        decel = lim.a_max * lim.brake
        v_cmd = min(self._cruise, math.sqrt(2.0 * decel * d), d / lim.dt)
        if error != 0.0:  # no faster than the turn rate can follow the pursuit's arc
            v_cmd = min(v_cmd, lim.omega_max * lim.lookahead / (2.0 * abs(math.sin(error))))
        return Command(v_cmd, omega_cmd, "drive")

    def _at(self, s: float) -> tuple[float, float]:
        """The point ``s`` metres along the polyline."""
        i = min(int(np.searchsorted(self._ends, s)), len(self._lengths) - 1)
        before = float(self._ends[i - 1]) if i > 0 else 0.0
        u = (self._pts[i + 1] - self._pts[i]) / self._lengths[i]
        x, y = self._pts[i] + u * min(max(s - before, 0.0), float(self._lengths[i]))
        return float(x), float(y)

    def _to_rest(self, v: float, omega: float) -> Command:
        tiny = 1e-9
        if abs(v) <= tiny and abs(omega) <= tiny:
            if not self.braked and len(self._lengths):
                self.shortfall = self._length - self.progress
            self.done = True
            self._braking = False
            return Command(0.0, 0.0, "rest")
        return Command(0.0, 0.0, "brake")

    def _locate(self, x: float, y: float) -> float:
        """Update the segment and the progress on it from the position; return the signed
        cross-track error (left of the path positive)."""
        last = len(self._lengths) - 1
        while True:
            a = self._pts[self._segment]
            u = (self._pts[self._segment + 1] - a) / self._lengths[self._segment]
            rx, ry = x - a[0], y - a[1]
            along = rx * u[0] + ry * u[1]
            cross = u[0] * ry - u[1] * rx
            seg_len = float(self._lengths[self._segment])
            if self._segment < last and along >= seg_len - self._limits.tolerance * 0.1:
                self._segment += 1
                continue
            self._t = float(min(max(along, 0.0), seg_len))
            return float(cross)
