"""The posterior precisions a state may carry at each grid index: the rows of the DP's tables.

After observations the posterior precision is the prior's plus 1/s(x)^2 of every look, whatever
was measured, so the precisions a state can reach at grid index j are known before solving:
sums of the looks' precisions up to j. Where that set is small it is the table's rows exactly;
elsewhere the rows are a log-even grid up to the reach ``Resolution.max_looks`` allows (the
package docstring, "Precision").
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from .resolution import Resolution

__all__ = ["CAP_TOLERANCE", "precision_nodes"]

FloatArray = NDArray[np.float64]

#: Relative slack of the precision reach (``Resolution.max_looks``): sums of 1/s^2 that equal
#: it in exact arithmetic must not fall on different sides in the tables and in the policy.
CAP_TOLERANCE = 1e-9


def _unique(values: FloatArray) -> FloatArray:
    """Sorted ``values`` without near-duplicates (log spacing under 1e-12)."""
    ordered = np.sort(values)
    keep = np.concatenate([[True], np.diff(np.log(ordered)) > 1e-12])
    result: FloatArray = ordered[keep]
    return result


def precision_nodes(
    noise: FloatArray, prior_precision: float, resolution: Resolution, *, reobserve: bool
) -> tuple[list[FloatArray], FloatArray]:
    """(log P nodes per grid index, cap per grid index) for looks of noise ``noise`` [m].

    The nodes of an index are the exact reachable set if it has at most ``n_precision``
    members, else ``n_precision`` log-even points from one look there up to the cap: the
    largest precision a state at that index may reach (inf at exact points, which need none).
    """
    looks = resolution.max_looks if reobserve else 1
    n_nodes = resolution.n_precision
    caps: FloatArray = np.full(noise.size, math.inf)
    result: list[FloatArray] = []
    # The exact precisions a state may carry when it arrives at index j (None once the
    # reachable sets grow beyond n_precision: they never shrink again).
    arrivals: FloatArray | None = np.array([prior_precision])
    total = 0.0  # sum of 1/s_l^2 over the noisy points up to index j
    for j, s in enumerate(noise):
        if s == 0.0:
            result.append(np.empty(0))
            continue
        increment = 1.0 / s**2
        total += increment
        cap = prior_precision + looks * total
        caps[j] = cap
        if arrivals is not None:
            reach = _reachable(arrivals, increment, cap, n_nodes, reobserve=reobserve)
            if reach is not None:
                result.append(np.log(reach))
                arrivals = _unique(np.concatenate([arrivals, reach]))
                continue
            arrivals = None
        low = prior_precision + increment
        result.append(np.linspace(math.log(low), math.log(cap), n_nodes))
    return result, caps


def _reachable(
    arrivals: FloatArray, increment: float, cap: float, limit: int, *, reobserve: bool
) -> FloatArray | None:
    """Precisions after one or (re-observing) more looks of precision ``increment`` from
    ``arrivals``, up to ``cap``; None when there are more than ``limit``."""
    if not reobserve:
        reach = _unique(arrivals + increment)
        return reach if reach.size <= limit else None
    counts = np.floor((cap * (1.0 + CAP_TOLERANCE) - arrivals) / increment).astype(np.intp)
    if counts.sum() > limit:
        return None
    reach = _unique(
        np.concatenate(
            [a + increment * np.arange(1, n + 1) for a, n in zip(arrivals, counts, strict=True)]
        )
    )
    return reach if reach.size <= limit else None
