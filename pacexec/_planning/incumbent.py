"""The incumbent rule, written once: which candidate is FP* (docs/model.md, section 3).

Every schedule of an episode (whole cycles, sliced cycles, refinement slices) chooses FP* by
it through :meth:`~pacexec._planning.episode.EpisodeState.best_plan`; the coarse pass by it
over its coarse costs.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["keep_incumbent"]


def keep_incumbent(c_temp: NDArray[np.float64], alive: NDArray[np.bool_], incumbent: int) -> int:
    """FP*: the cheapest live candidate (the earlier one on a tie) if it is strictly cheaper
    than ``incumbent`` or ``incumbent`` has been passed; else ``incumbent``.

    With the feasible plan's candidate as ``incumbent`` this is "the cheapest candidate if it
    beats the feasible plan", the rule of cycle 0.
    """
    live = np.flatnonzero(alive)
    best = int(live[np.argmin(c_temp[live])])
    if not alive[incumbent] or c_temp[best] < c_temp[incumbent]:
        return best
    return incumbent
