"""Layer 3, the robot: the protocol the executive drives, a simulated robot, injected faults.

As httpx keeps a transport's interface beside its implementations and its test double.
"""

from .faults import FaultPlan as FaultPlan
from .faults import FaultRule as FaultRule
from .faults import FaultyRobot as FaultyRobot
from .protocol import Robot as Robot
from .simulated import SimulatedRobot as SimulatedRobot
