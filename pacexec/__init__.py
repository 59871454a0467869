"""pacexec: planning and acting in parallel for a mobile robot.

Users import from ``pacexec``; every module whose name starts with an underscore is private.
"""

from __future__ import annotations

from ._errors import ClockError as ClockError
from ._errors import DataSetError as DataSetError
from ._errors import DeadlockError as DeadlockError
from ._errors import LivelockError as LivelockError
from ._errors import MissionError as MissionError
from ._errors import MotionError as MotionError
from ._errors import ObservationError as ObservationError
from ._errors import PacexecError as PacexecError
from ._errors import PlannerError as PlannerError
from ._errors import ScenarioError as ScenarioError
from ._errors import UnsupportedOnVirtualClock as UnsupportedOnVirtualClock

__version__ = "0.1.0"

__all__ = [
    "ClockError",
    "DataSetError",
    "DeadlockError",
    "LivelockError",
    "MissionError",
    "MotionError",
    "ObservationError",
    "PacexecError",
    "PlannerError",
    "ScenarioError",
    "UnsupportedOnVirtualClock",
]
