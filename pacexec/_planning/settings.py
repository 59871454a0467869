"""The planner's settings: how it discretises the problem and what its compute costs.

These describe the planner, not the world (docs/model.md §1, "Planner settings"), so they live
here rather than on :class:`~pacexec.World`: the candidate grid, the bins K of an expanded
unknown state, the modelled cost ``tau`` of one (bin x action) evaluation, and how a cycle's
compute time is charged to the clock. A scenario file gives them in its ``planner:`` section.
"""

from __future__ import annotations

import math
from typing import Literal, Self, get_args

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field, model_validator

from .._model.world import MAX_SECONDS, World, check_vision_on_grid

__all__ = ["MAX_EVALUATIONS", "MAX_FACTOR", "TIMINGS", "PlannerSettings", "Timing"]

Timing = Literal["modelled", "measured", "none"]
"""How a cycle is charged: ``tau`` x evaluations, measured CPU time x ``factor``, or nothing."""

TIMINGS: tuple[Timing, ...] = get_args(Timing)

#: The limit of a measured planner's slowdown factor.
MAX_FACTOR = 1e6

#: The most (bin x action) evaluations a scenario's first refinement cycle may predict
#: (:meth:`PlannerSettings.first_refinement`). Measured at 3-10 us an evaluation (more for
#: larger grids), that is a cycle of a few seconds to half a minute; the defaults need far fewer
#: (:meth:`PlannerSettings.first_refinement`).
MAX_EVALUATIONS = 2_000_000


class PlannerSettings(BaseModel):
    """How the anytime planner discretises the problem and charges its compute time.

    One set of defaults, docs/model.md's: 21 grid points, K = 8 bins, tau = 50 ms (planning
    is then about 13 % of a sequential mission in the default world).
    """

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    n_grid: int = Field(
        default=21, ge=2, le=10_001, description="candidate observation points on [x0, x*]"
    )
    n_bins: int = Field(default=8, ge=1, le=1024, description="bins K of an expanded unknown state")
    tau: float = Field(
        default=0.05,
        ge=0.0,
        description="modelled compute time of one (bin x action) evaluation [s]",
    )
    timing: Timing = Field(
        default="modelled",
        description="modelled: tau per evaluation (deterministic); measured: CPU time x factor; "
        "none: planning takes no time",
    )
    factor: float = Field(
        default=1.0, gt=0.0, le=MAX_FACTOR, description="slowdown factor of measured timing"
    )
    min_reach: float = Field(
        default=1e-6,
        ge=0.0,
        lt=1.0,
        description="open nodes reached with a lower probability are pruned",
    )
    spacing: float = Field(
        default=0.5,
        gt=0.0,
        le=1e6,
        description="spacing of a 2-D map's square lattice of candidate points [m] (a map only)",
    )
    data: str | None = Field(
        default=None,
        description="learned data set of the improvement predictor (a file made by `pacexec "
        "learn`, relative to the working directory); null: the one shipped with pacexec",
    )

    @model_validator(mode="after")
    def _check_cycle(self) -> Self:
        cycle = self.tau * self.n_bins * self.n_grid
        if not (math.isfinite(cycle) and cycle <= MAX_SECONDS):
            raise ValueError(
                f"the first planning cycle would take tau x n_bins x n_grid = {cycle:.3g} s; "
                f"expected at most {MAX_SECONDS:g} s"
            )
        return self

    def first_refinement(self) -> int:
        """Evaluations of the first refinement (cycle 1) at most: every candidate expanded.

        Cycle 0 costs K evaluations a candidate; expanding the open node of the candidate at
        grid index i costs K x (n_grid - i) (its next points are the grid points in [x, x*], a
        look again in place included), so cycle 1 costs K (n_grid (n_grid + 1) / 2 - 1) when
        every candidate but x* is still in the FSS (later cycles cost more: deeper nodes and
        the live alternatives below the root).
        """
        return self.n_bins * (self.n_grid * (self.n_grid + 1) // 2 - 1)

    def grid(self, world: World) -> NDArray[np.float64]:
        """Candidate observation points, evenly spaced on [x0, x*], x* included."""
        return world.candidate_points(self.n_grid)

    def check(self, world: World) -> None:
        """Raise ValueError unless these settings can plan in ``world`` (vision on the grid)."""
        check_vision_on_grid(world, self.n_grid)
