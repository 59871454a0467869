"""What one task yields: every strategy's mission on one world, and its line in the store."""

from __future__ import annotations

import json
from dataclasses import dataclass

__all__ = ["MissionRow", "TaskResult"]


@dataclass(frozen=True, slots=True)
class MissionRow:
    """One strategy's mission on one world: the figures a sweep keeps."""

    strategy: str
    mission_time: float
    planning_time: float
    idle_time: float
    route: str | None
    cycles: int
    episodes: int
    observations: int
    outcome: str


@dataclass(frozen=True, slots=True)
class TaskResult:
    """Every strategy's mission on the task's world (the unit the store keeps, one line)."""

    p: float
    sample: int
    true_width: float
    mission_seed: int
    missions: tuple[MissionRow, ...]

    @property
    def key(self) -> tuple[float, int]:
        return (self.p, self.sample)

    def mission(self, strategy: str) -> MissionRow:
        for row in self.missions:
            if row.strategy == strategy:
                return row
        raise KeyError(strategy)

    def to_json(self) -> str:
        document = {
            "p": self.p,
            "sample": self.sample,
            "true_width": self.true_width,
            "mission_seed": self.mission_seed,
            "missions": [
                {field: getattr(row, field) for field in MissionRow.__slots__}
                for row in self.missions
            ],
        }
        return json.dumps(document, sort_keys=True)

    @classmethod
    def from_json(cls, line: str) -> TaskResult:
        document = json.loads(line)
        return cls(
            p=float(document["p"]),
            sample=int(document["sample"]),
            true_width=float(document["true_width"]),
            mission_seed=int(document["mission_seed"]),
            missions=tuple(MissionRow(**row) for row in document["missions"]),
        )
