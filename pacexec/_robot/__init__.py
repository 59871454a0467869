"""Layer 3, the robot: the protocol the executive drives, simulated robots (on the corridor's
line, :class:`SimulatedRobot`; on a 2-D map, :class:`MapRobot`), injected faults.

As httpx keeps a transport's interface beside its implementations and its test double.
"""

from .faults import FaultPlan as FaultPlan
from .faults import FaultRule as FaultRule
from .faults import FaultyRobot as FaultyRobot
from .map_robot import MapRobot as MapRobot
from .protocol import Robot as Robot
from .simulated import SimulatedRobot as SimulatedRobot
