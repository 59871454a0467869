"""Fault injection: a robot whose calls fail, stall or lose their link on a seeded plan.

:class:`FaultyRobot` wraps any :class:`~pacexec.Robot` (the simulated one, or a user's own) and
passes every call through, except those a :class:`FaultPlan` picks. The observer is the robot's
``observe`` call, so the same plan injects faults into motion and into vision::

    plan = FaultPlan(rules=(
        FaultRule(call="observe", nth=1, times=2),                 # the 1st and 2nd observe raise
        FaultRule(call="move_to", nth=3, effect="delay", delay=0.5),  # the 3rd move_to is late
        FaultRule(call="any", probability=0.01, effect="drop"),     # 1 % of calls drop the link
    ))
    robot = FaultyRobot(SimulatedRobot(world, true_width=0.8, rng=rng), plan, seed=7)

A scenario file injects the same into the missions the CLI runs, in a ``faults:`` section::

    faults:
      seed: 7            # of the probability draws; default: the scenario's seed
      rules:
        - {call: observe, nth: 1, times: 2}
        - {call: move_to, nth: 3, effect: delay, delay: 0.5}

Which calls a rule picks: ``nth`` picks the n-th call of ``call`` (counted from 1; ``"any"``
counts every call) and the ``times - 1`` calls after it; ``probability`` picks each call of
``call`` with that probability, drawn from the plan's seeded generator (one draw per call for
each probability rule that names it, whether or not an earlier rule fired, so the draws do not
depend on the other rules). The first rule that picks a call decides what happens to it:

``raise``
    the call raises :class:`~pacexec.InjectedFault` at once;
``hang``
    the call never answers (the executive's deadline ends it: give ``call_timeout``);
``delay``
    the call answers ``delay`` seconds late, then does what it was asked;
``drop``
    the link goes down: this call and every later one raise :class:`ConnectionResetError`.
    The robot's own side stops the robot when its link drops (as a robot server with a
    dead-man switch does), so a dropped robot stands where it was.

Time comes from the running loop only, so a fault plan on the virtual clock gives the same trace
every run.
"""

from __future__ import annotations

import asyncio
from collections.abc import Awaitable, Callable
from dataclasses import dataclass
from typing import Any, Generic, Literal, Self, TypeVar, get_args

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from .._errors import InjectedFault
from .._model.space import Point
from .protocol import Robot

__all__ = ["CallName", "Effect", "FaultPlan", "FaultRule", "FaultyRobot", "Injection"]

T = TypeVar("T")

CallName = Literal["position", "move_to", "stop", "arrived", "observe", "any"]
"""The robot calls a rule can pick; ``any`` is every call."""
Effect = Literal["raise", "hang", "delay", "drop"]
"""What happens to a picked call."""

#: A spawn key of the mission's seed that no other random stream uses.
_FAULT_STREAM = 2


class FaultRule(BaseModel):
    """One rule of a :class:`FaultPlan`: which calls fail, and how."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    call: CallName = Field(description="the robot call to pick: " + ", ".join(get_args(CallName)))
    effect: Effect = Field(
        default="raise",
        description="raise: raise InjectedFault; hang: never answer; delay: answer `delay` s "
        "late; drop: the link goes down for good",
    )
    nth: int | None = Field(
        default=None, ge=1, description="pick the n-th call (from 1), and the `times - 1` after it"
    )
    times: int = Field(default=1, ge=1, description="how many calls from the n-th one")
    probability: float | None = Field(
        default=None, gt=0.0, le=1.0, description="pick each call with this probability"
    )
    delay: float = Field(default=0.0, ge=0.0, description="lateness of effect delay [s]")

    @model_validator(mode="after")
    def _check(self) -> Self:
        if (self.nth is None) == (self.probability is None):
            raise ValueError(
                "give nth (pick the n-th call) or probability (pick each call at random), "
                "exactly one of them"
            )
        if self.times != 1 and self.nth is None:
            raise ValueError("times applies to a rule with nth only")
        if self.effect == "delay" and self.delay <= 0.0:
            raise ValueError("effect delay needs delay > 0 [s]")
        if self.effect != "delay" and self.delay != 0.0:
            raise ValueError(f"delay applies to effect delay only, not to {self.effect}")
        return self

    def picks(self, n: int) -> bool:
        """Whether the ``n``-th call of this rule's kind falls in its ``nth`` range."""
        return self.nth is not None and self.nth <= n < self.nth + self.times


class FaultPlan(BaseModel):
    """The faults to inject into one robot (or one mission's robot): rules and their seed."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    seed: int | None = Field(
        default=None, ge=0, description="seed of the probability draws; null: the mission's seed"
    )
    rules: tuple[FaultRule, ...] = Field(default=(), description="checked in order")

    @field_validator("rules", mode="before")
    @classmethod
    def _rules_from_a_list(cls, value: Any) -> Any:
        # YAML gives lists; strict validation of a tuple wants a tuple.
        return tuple(value) if isinstance(value, list) else value

    def rng(self, seed: int) -> np.random.Generator:
        """The generator of the probability draws: the plan's seed, else ``seed`` (the mission's).

        It is spawned apart from a mission's width and noise streams, so injecting faults
        changes neither the width a seed samples nor the noise it draws.
        """
        entropy = seed if self.seed is None else self.seed
        return np.random.default_rng(np.random.SeedSequence(entropy, spawn_key=(_FAULT_STREAM,)))

    @property
    def needs_deadline(self) -> bool:
        """Whether a rule makes a call hang (the executive then needs a call deadline)."""
        return any(rule.effect == "hang" for rule in self.rules)


@dataclass(frozen=True, slots=True)
class Injection:
    """One fault that was injected: the call, its number among calls of its kind, the effect."""

    call: str
    n: int
    effect: Effect
    time: float
    """The running loop's time when the call was made [s]."""


class FaultyRobot(Generic[Point]):
    """A :class:`~pacexec.Robot` that passes each call to ``robot`` unless ``plan`` picks it.

    ``seed`` (or ``rng``) drives the plan's probability rules; see the module documentation for
    the rules. :attr:`injections` lists what was injected, in order; :attr:`dropped` says
    whether the link went down.
    """

    def __init__(
        self,
        robot: Robot[Point],
        plan: FaultPlan,
        *,
        seed: int = 0,
        rng: np.random.Generator | None = None,
    ) -> None:
        self.robot = robot
        self.plan = plan
        self._rng = plan.rng(seed) if rng is None else rng
        self._counts: dict[str, int] = {}
        self.injections: list[Injection] = []
        self.dropped = False

    # -- the Robot protocol ----------------------------------------------------------------

    async def position(self) -> Point:
        """The wrapped robot's position, unless the plan picks this call."""
        return await self._through("position", self.robot.position)

    async def move_to(self, target: Point, speed: float) -> float:
        """The wrapped robot's move_to, unless the plan picks this call."""
        return await self._through("move_to", lambda: self.robot.move_to(target, speed))

    async def stop(self) -> Point:
        """The wrapped robot's stop, unless the plan picks this call."""
        return await self._through("stop", self.robot.stop)

    async def arrived(self) -> Point:
        """The wrapped robot's arrived, unless the plan picks this call."""
        return await self._through("arrived", self.robot.arrived)

    async def observe(self, duration: float) -> float:
        """The wrapped robot's observe, unless the plan picks this call."""
        return await self._through("observe", lambda: self.robot.observe(duration))

    # -- internals -------------------------------------------------------------------------

    async def _through(self, call: str, forward: Callable[[], Awaitable[T]]) -> T:
        if self.dropped:
            raise ConnectionResetError(f"connection dropped: {call}() after the link went down")
        n = self._counts[call] = self._counts.get(call, 0) + 1
        total = self._counts["any"] = self._counts.get("any", 0) + 1
        rule = self._pick(call, n, total)
        if rule is None:
            return await forward()
        loop = asyncio.get_running_loop()
        self.injections.append(Injection(call, n, rule.effect, loop.time()))
        what = f"{call}() call {n}"
        if rule.effect == "raise":
            raise InjectedFault(f"injected fault: {what}")
        if rule.effect == "hang":
            await loop.create_future()  # nobody ever sets it: the call never answers
        if rule.effect == "delay":
            await asyncio.sleep(rule.delay)
            return await forward()
        # drop: the robot's side of the link stops the robot, then the link is gone.
        self.dropped = True
        await self.robot.stop()
        raise ConnectionResetError(f"connection dropped (injected) at {what}")

    def _pick(self, call: str, n: int, total: int) -> FaultRule | None:
        chosen: FaultRule | None = None
        for rule in self.plan.rules:
            if rule.call not in (call, "any"):
                continue
            if rule.probability is not None:
                hit = bool(self._rng.random() < rule.probability)  # drawn for every rule
            else:
                hit = rule.picks(total if rule.call == "any" else n)
            if hit and chosen is None:
                chosen = rule
        return chosen
