"""Layer 3, the robot: the protocol the executive drives, simulated robots (on the corridor's
line, :class:`SimulatedRobot`; on a 2-D map, :class:`MapRobot` and IR-SIM's
:class:`IRSimRobot`), injected faults.

As httpx keeps a transport's interface beside its implementations and its test double.
"""

from .faults import FaultPlan as FaultPlan
from .faults import FaultRule as FaultRule
from .faults import FaultyRobot as FaultyRobot
from .follower import DriveLimits as DriveLimits
from .irsim_robot import IRSimRobot as IRSimRobot
from .map_robot import MapRobot as MapRobot
from .protocol import Robot as Robot
from .simulated import SimulatedRobot as SimulatedRobot
