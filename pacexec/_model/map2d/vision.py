"""What the camera sees: line of sight, range and viewing angle, and the noise of a look.

A look at q aimed at gate j (midpoint m, normal n towards the robot's side) sees it when the
segment q-m stays in the sight space (walls and obstacles block it, gates do not), |q - m| is
within range, and the angle theta between m - q and -n is at most the largest angle. Its noise
is s = a * max(0, |q - m| - d_exact)^n / cos(theta): the 1-D camera's growth with distance,
and a slanted view foreshortens the gap. Within d_exact a look is exact (s = 0, whatever n).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from shapely.geometry.base import BaseGeometry

from .paths import segments_inside
from .spec import VisionSpec

__all__ = ["RANGE_TOLERANCE", "view_angle_cosine", "visible", "vision_noise"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

#: Slack [m, and in cosine] on the range and angle tests, so that a point placed exactly at
#: the range (a 1-D camera whose range ends at x0) is not lost to rounding.
RANGE_TOLERANCE = 1e-9


def view_angle_cosine(points: FloatArray, midpoint: FloatArray, normal: FloatArray) -> FloatArray:
    """cos(theta) of the view from each point to the gate (1 at the midpoint itself)."""
    towards = midpoint[None, :] - points
    distance = np.hypot(towards[:, 0], towards[:, 1])
    safe = np.where(distance > 0.0, distance, 1.0)
    cosine = -(towards @ normal) / safe
    return np.asarray(np.where(distance > 0.0, cosine, 1.0), dtype=np.float64)


def visible(
    points: FloatArray,
    midpoint: FloatArray,
    normal: FloatArray,
    vision: VisionSpec,
    sight: BaseGeometry,
) -> BoolArray:
    """Whether each of ``points`` (N, 2) sees the gate at ``midpoint`` facing ``normal``."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    distance = np.hypot(*(points - midpoint[None, :]).T)
    cosine = view_angle_cosine(points, midpoint, normal)
    least_cosine = math.cos(math.radians(vision.max_angle_deg))
    near_and_facing = (distance <= vision.range + RANGE_TOLERANCE) & (
        cosine >= least_cosine - RANGE_TOLERANCE
    )
    out = np.zeros(len(points), dtype=bool)
    which = np.flatnonzero(near_and_facing)
    if len(which):
        out[which] = segments_inside(
            sight, points[which], np.broadcast_to(midpoint, (len(which), 2))
        )
    return out


def vision_noise(
    points: FloatArray, midpoint: FloatArray, normal: FloatArray, vision: VisionSpec
) -> FloatArray:
    """s_j(q) for each point, whether it sees the gate or not (the caller masks by
    :func:`visible`); a view at or beyond 90 degrees gets inf."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    distance = np.hypot(*(points - midpoint[None, :]).T)
    beyond = np.maximum(distance - vision.d_exact, 0.0)
    cosine = view_angle_cosine(points, midpoint, normal)
    with np.errstate(divide="ignore"):
        s = np.where(
            cosine > 0.0, vision.a * beyond**vision.n / np.where(cosine > 0.0, cosine, 1.0), np.inf
        )
    # 0**0 == 1 would make an n = 0 camera noisy within d_exact; the page says exact there.
    return np.asarray(np.where(beyond > 0.0, s, 0.0), dtype=np.float64)
