"""The robot as the executive sees it: a small async protocol of five coroutines.

A robot's positions are points of its world (:class:`~pacexec._model.space.WorldModel`):
``Robot[float]`` on the corridor, ``Robot[tuple[float, float]]`` on a map. On the corridor,
coordinates are the gate world's line (docs/model.md's Fig. 7)::

    hallway (x < x0) <---- x0 ------------- x* --[gate at x_gate]---- l_after ----> destination

A position ``x >= x0`` lies on the corridor towards the gate; the hallway of the detour is drawn
to the left of ``x0``, so ``x0 - s`` is ``s`` metres into it. The destination is therefore
reached at ``x_gate + l_after`` through the gate, or at ``x0 - l_detour`` through the hallway
(:func:`gate_destination`, :func:`detour_destination`). A real robot maps these to its own
navigation goals.

Every method of :class:`Robot` is a coroutine, so a robot behind a network connection (or one
with injected faults and delays) fits as it is; the executive puts its own deadline around each
call and turns a timeout or an exception into :class:`~pacexec.MotionError`.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from .._model.space import Point

__all__ = ["Robot"]


@runtime_checkable
class Robot(Protocol[Point]):
    """What the executive needs of a robot. Positions are points of its world (line
    coordinates [m] on the corridor).

    Motion is commanded, not awaited: :meth:`move_to` starts (or redirects) a move and returns
    at once, so the executive can keep reading planner reports while the robot drives; it
    awaits :meth:`arrived` only when it has nothing else to do.
    """

    async def position(self) -> Point:
        """Where the robot is now."""
        ...

    async def move_to(self, target: Point, speed: float) -> float:
        """Head for ``target`` at ``speed`` [m/s] from wherever the robot is, also mid-move.

        Returns at once with the predicted arrival time on the running loop's clock; the robot
        stops at ``target`` (or earlier, when something blocks its way, such as a gate too
        narrow to pass).
        """
        ...

    async def stop(self) -> Point:
        """Stop where the robot is; return that position."""
        ...

    async def arrived(self) -> Point:
        """Wait until the current move has ended; return the position where it ended.

        A position short of the target means the way was blocked.
        """
        ...

    async def observe(self, duration: float) -> float:
        """Observe the gate for ``duration`` seconds, standing; return the measured width [m]."""
        ...
