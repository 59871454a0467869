"""The scenarios the improvement predictor learns from (the shipped set's and a quick one).

Apart from :mod:`.learn` so that the predictor can check the shipped data set against the
default grid without importing the learner (which imports the predictor).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from itertools import product
from typing import Any

from ..._model.world import World
from ..settings import PlannerSettings

__all__ = ["DEFAULT_GRID", "QUICK_GRID", "CorridorScenario", "LearnGrid"]


@dataclass(frozen=True, slots=True)
class CorridorScenario:
    """A scenario of a :class:`LearnGrid`: the world's fields and the start position
    (picklable: a worker process builds the world)."""

    fields: dict[str, Any]
    origin: float

    def build(self) -> tuple[World, float, float]:
        """(world, origin, 1.0: the corridor's nodes are recorded in plain seconds)."""
        return World.model_validate(self.fields), self.origin, 1.0


@dataclass(frozen=True, slots=True)
class LearnGrid:
    """The scenario parameters the learning phase solves (their product), and its sampling."""

    p_passable: tuple[float, ...] = (0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95)
    """Prior probabilities that the gate is passable."""
    sigma0: tuple[float, ...] = (0.05, 0.1, 0.2, 0.3)
    """Prior standard deviations of the gate width [m]."""
    vision_a: tuple[float, ...] = (0.005, 0.01, 0.02)
    """Vision noise coefficients a."""
    geometry: tuple[tuple[float, float], ...] = ((10.0, 30.0), (10.0, 50.0), (6.0, 20.0))
    """(x*, l_detour) pairs [m]; the gate stays 0.5 m beyond x*."""
    start: tuple[float, ...] = (0.0, 0.5)
    """Start positions as fractions of [x0, x*] (snapped to the grid)."""
    n_grid: int = 21
    n_bins: int = 8
    min_reach: float = 1e-6
    max_steps: int = 12
    """Refinement steps per scenario at most."""
    nodes_per_scenario: int = 2000
    nodes_per_set: int = 3000
    seed: int = 1998

    def worlds(self) -> list[tuple[World, float]]:
        """Every scenario: (world, start position), in a fixed order."""
        out: list[tuple[World, float]] = []
        for p, s0, a, (x_star, l_detour), start in product(
            self.p_passable, self.sigma0, self.vision_a, self.geometry, self.start
        ):
            world = World(
                p_passable=p,
                sigma0=s0,
                vision_a=a,
                x_star=x_star,
                x_gate=x_star + 0.5,
                l_detour=l_detour,
            )
            grid = self.settings.grid(world)
            origin = float(grid[round(start * (self.n_grid - 1))])
            out.append((world, origin))
        return out

    def scenarios(self) -> list[CorridorScenario]:
        """Every scenario as the learning run solves it (:meth:`worlds`, picklable)."""
        return [CorridorScenario(world.model_dump(), origin) for world, origin in self.worlds()]

    @property
    def settings(self) -> PlannerSettings:
        """The planner settings every scenario of the grid is solved with."""
        return PlannerSettings(n_grid=self.n_grid, n_bins=self.n_bins, min_reach=self.min_reach)

    def to_dict(self) -> dict[str, Any]:
        """The parameters as JSON-ready data (recorded in the data set's header)."""
        d = asdict(self)
        d["geometry"] = [list(g) for g in self.geometry]
        return {k: list(v) if isinstance(v, tuple) else v for k, v in d.items()}


#: The grid of the shipped data set.
DEFAULT_GRID = LearnGrid()
#: A small grid for tests and ``learn --quick`` (3 scenarios, a few seconds).
QUICK_GRID = LearnGrid(
    p_passable=(0.1, 0.4, 0.8),
    sigma0=(0.2,),
    vision_a=(0.01,),
    geometry=((10.0, 30.0),),
    start=(0.0,),
    nodes_per_scenario=600,
    nodes_per_set=400,
)
