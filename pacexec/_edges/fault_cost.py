"""What injected faults cost: the same mission without them, term by term.

A scenario's ``faults:`` make a mission later only where the robot had to stand for them: a
late answer while the robot drives on costs nothing, a failed observation costs the time it
took plus the retry. The honest measure is the difference from the same mission (same seed,
width and noise: the fault plan draws from its own stream) with no faults, which the virtual
clock runs in milliseconds; :func:`fault_cost` runs it and :func:`describe_faults` says it in
one line, per term of ``mission = motion + observation + idle + waiting``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from .._clock import run
from .._executive import MissionResult
from .._robot import FaultPlan
from .._robot.faults import Injection
from .mission import Mission
from .scenario import Scenario

__all__ = ["TERMS", "FaultCost", "describe_faults", "fault_cost"]

#: The terms of a mission's time, in the order the summary adds them up.
TERMS = ("motion", "observation", "idle", "waiting")


@dataclass(frozen=True, slots=True)
class FaultCost:
    """The faults injected into a mission, and the same mission without them."""

    injections: tuple[Injection, ...]
    with_faults: MissionResult[float]
    without: MissionResult[float]

    @property
    def cost(self) -> float:
        """Mission time lost to the faults [s] (negative if they happened to save time)."""
        return self.with_faults.mission_time - self.without.mission_time

    def term(self, name: str) -> float:
        """The difference in one term of the mission time (:data:`TERMS`)."""
        return _term(self.with_faults, name) - _term(self.without, name)


def _term(result: MissionResult[float], name: str) -> float:
    value: float = getattr(result, f"{name}_time")
    return value


def injections_of(mission: Mission) -> tuple[Injection, ...]:
    """The faults the mission's robot injected (none unless its scenario has ``faults:``)."""
    return tuple(getattr(mission.executive.robot, "injections", ()))


def fault_cost(mission: Mission, result: MissionResult[float]) -> FaultCost | None:
    """Run ``mission``'s scenario again without faults (virtual clock); None if none fired."""
    injections = injections_of(mission)
    if not injections:
        return None
    clean: Scenario = mission.scenario.model_copy(update={"faults": FaultPlan()})
    baseline = Mission(clean, strategy=mission.strategy)
    return FaultCost(injections, result, run(baseline.run(), clock="virtual"))


#: The call numbers the fault line lists per call before it says how many there were.
SHOWN_CALLS = 5


def _what(injections: Sequence[Injection]) -> str:
    parts: list[str] = []
    for call in dict.fromkeys(i.call for i in injections):
        of_call = [i for i in injections if i.call == call]
        numbers = ", ".join(f"#{i.n}" for i in of_call[:SHOWN_CALLS])
        if len(of_call) > SHOWN_CALLS:  # a rule of every call: hundreds of numbers
            numbers += f", ... ({len(of_call)} calls)"
        effects = "/".join(dict.fromkeys(i.effect for i in of_call))
        parts.append(f"{call} {numbers} {effects}")
    return "; ".join(parts)


def describe_faults(cost: FaultCost) -> str:
    """``3 injected (observe #1, #2 raise; ...) cost +0.00 s: motion +0.00, ...``.

    The cost is against the same mission without faults, whose time ends the line.
    """
    terms = ", ".join(f"{name} {cost.term(name):+.2f}" for name in TERMS)
    return (
        f"{len(cost.injections)} injected ({_what(cost.injections)}) cost {cost.cost:+.2f} s: "
        f"{terms} ({cost.without.mission_time:.2f} s without them)"
    )
