"""Low-level clock names, for code that extends pacexec's clock (as ``trio.lowlevel``).

Most programs need only :func:`pacexec.run` and :func:`pacexec.compute`. Here are the pieces
under them: holding the virtual clock while work that takes time runs elsewhere
(:func:`hold`, :class:`Hold`), charging modelled time (:func:`charge`), telling the clocks
apart (:func:`is_virtual`), the wall clock's loop factory, and the livelock limit.
"""

from __future__ import annotations

from ._clock import (
    DEFAULT_MAX_IDLE_ITERATIONS,
    Hold,
    VirtualEventLoop,
    charge,
    hold,
    is_virtual,
    wall_event_loop,
)

__all__ = [
    "DEFAULT_MAX_IDLE_ITERATIONS",
    "Hold",
    "VirtualEventLoop",
    "charge",
    "hold",
    "is_virtual",
    "wall_event_loop",
]
