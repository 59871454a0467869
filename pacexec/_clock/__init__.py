"""Layer 1, the clock: a virtual-time event loop, ``run()``, and charging compute to the clock.

Knows nothing of robots. Low-level names (:class:`Hold`, :func:`hold`, :func:`charge`) are
also in :mod:`pacexec.lowlevel`.
"""

from .compute import charge as charge
from .compute import compute as compute
from .loop import DEFAULT_MAX_IDLE_ITERATIONS as DEFAULT_MAX_IDLE_ITERATIONS
from .loop import VirtualEventLoop as VirtualEventLoop
from .loop import hold as hold
from .loop import is_virtual as is_virtual
from .outside import Hold as Hold
from .run import run as run
from .wall import wall_event_loop as wall_event_loop
