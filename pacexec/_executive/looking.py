"""Observing where the robot stands: the tries, the belief update, the classification, the books.

Split out of :mod:`pacexec._executive.executive`: an observation is the robot's one action
besides motion, and it goes through the same calls, ledger and sink as motion does
(:class:`~pacexec._executive.motion.Motion`).
"""

from __future__ import annotations

from .._errors import ObservationError
from .._model.classification import Classification, classify
from .._model.space import Point, WorldModel, updated_belief
from .._model.world import Belief
from .motion import Motion
from .results import Observation

__all__ = ["observe_here", "place"]


def place(point: object) -> str:
    """A point for a message: ``x=4`` on a line, ``(1.5, 4.5)`` on a map."""
    if isinstance(point, float | int):
        return f"x={point:g}"
    if isinstance(point, tuple):
        return "(" + ", ".join(f"{v:g}" for v in point) + ")"
    return str(point)


async def observe_here(
    world: WorldModel[Point], motion: Motion[Point], belief: Belief, retries: int
) -> tuple[Belief, Classification]:
    """Observe where the robot stands, up to ``retries`` more times after a failure; update
    ``belief`` and classify it. Every try is booked; the last failure is raised with the count."""
    calls, books, now = motion.calls, motion.ledger, motion.now
    x = await motion.read_position()
    tries = 1 + retries
    for attempt in range(1, tries + 1):
        t_start = now()
        try:
            z = await calls.observe(world.t_obs)
            break
        except ObservationError as exc:
            motion.sink.event(
                "observation-failed", x=x, attempt=attempt, tries=tries, error=str(exc)
            )
            if attempt >= tries:
                raise ObservationError(f"{exc} ({tries} tries at {place(x)})") from exc
        finally:
            books.observed(t_start, now())
    s = world.noise(x)
    new = updated_belief(belief, z, s)
    verdict = classify(world, new)
    books.observations.append(
        Observation(
            position=x, time=now(), measurement=float(z), classification=verdict,
            mu=new.mu, sigma=new.sigma,
        )
    )  # fmt: skip
    motion.sink.event(
        "observation", x=x, z=z, s=s, mu=new.mu, sigma=new.sigma, classification=verdict
    )
    return new, verdict
