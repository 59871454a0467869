"""The candidate lattice: square, aligned to the start, clipped to the map's bounding box.

Order (stable and documented): rows of increasing y, within a row increasing x; that is, sorted
by the lattice indices (iy, ix) with the start at (0, 0).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["lattice_points"]

FloatArray = NDArray[np.float64]


def lattice_points(
    start: tuple[float, float], spacing: float, bounds: tuple[float, float, float, float]
) -> FloatArray:
    """Every point start + spacing * (i, j), i and j integers, within ``bounds``
    (xmin, ymin, xmax, ymax), in row-major order (y, then x)."""
    xmin, ymin, xmax, ymax = bounds
    x0, y0 = start
    # Integer indices first, then one multiplication each: a point is start + spacing * i
    # exactly as a 1-D grid computes it, not an accumulated sum.
    i = np.arange(math.ceil((xmin - x0) / spacing), math.floor((xmax - x0) / spacing) + 1)
    j = np.arange(math.ceil((ymin - y0) / spacing), math.floor((ymax - y0) / spacing) + 1)
    jj, ii = np.meshgrid(j, i, indexing="ij")
    return np.stack([x0 + spacing * ii.ravel(), y0 + spacing * jj.ravel()], axis=1)
