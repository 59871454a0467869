"""pacexec: planning and acting in parallel for a mobile robot.

The method of Miura and Shirai (1998): an anytime planner narrows the feasible subgoal space
cycle by cycle while the robot keeps moving in ways every remaining candidate agrees with, and
the robot commits when more thinking costs more than it gains. Planner and motion run as asyncio
tasks; :class:`VirtualEventLoop` runs a mission in virtual time, deterministically.

Embedding pacexec in an asyncio program takes three pieces:

- a motion controller: a class with the five coroutines of :class:`Robot` (``position``,
  ``move_to``, ``stop``, ``arrived``, ``observe``); optionally an own :class:`Planner` and own
  criteria (:class:`Consistency`, :class:`Commitment`), combined in a :class:`Strategy`;
- ``result = await Executive(world, robot, planner, strategy, trace=trace).run()`` inside the
  program's running loop, on the wall clock or on the virtual one (:func:`run`);
- the :class:`MissionResult` it returns (``outcome``, ``cause``, times, observations) and the
  :class:`Trace` of its events, JSON lines in a :class:`TraceSink`.

The ``examples/`` folder shows each: a robot behind a TCP connection, an application with a
telemetry task and a watchdog, a user's pytest tests on the virtual clock. :mod:`pacexec.testing`
has the pytest marker and a scripted planner; :class:`FaultyRobot` injects faults.

Users import from ``pacexec``; every module whose name starts with an underscore is private.
"""

from __future__ import annotations

from ._clock.loop import Hold as Hold
from ._clock.loop import VirtualEventLoop as VirtualEventLoop
from ._clock.loop import charge as charge
from ._clock.loop import compute as compute
from ._clock.loop import hold as hold
from ._clock.loop import is_virtual as is_virtual
from ._clock.loop import run as run
from ._errors import ClockError as ClockError
from ._errors import DataSetError as DataSetError
from ._errors import DeadlockError as DeadlockError
from ._errors import InjectedFault as InjectedFault
from ._errors import LivelockError as LivelockError
from ._errors import MissionError as MissionError
from ._errors import MotionError as MotionError
from ._errors import ObservationError as ObservationError
from ._errors import PacexecError as PacexecError
from ._errors import PlannerError as PlannerError
from ._errors import ScenarioError as ScenarioError
from ._errors import UnsupportedOnVirtualClock as UnsupportedOnVirtualClock
from ._executive.executive import STRATEGIES as STRATEGIES
from ._executive.executive import Classification as Classification
from ._executive.executive import Commitment as Commitment
from ._executive.executive import Consistency as Consistency
from ._executive.executive import CycleRecord as CycleRecord
from ._executive.executive import CycleView as CycleView
from ._executive.executive import Executive as Executive
from ._executive.executive import Mission as Mission
from ._executive.executive import MissionResult as MissionResult
from ._executive.executive import Observation as Observation
from ._executive.executive import Strategy as Strategy
from ._executive.executive import Verdict as Verdict
from ._executive.executive import assess as assess
from ._executive.executive import free_commitment as free_commitment
from ._executive.executive import get_strategy as get_strategy
from ._executive.executive import paper_commitment as paper_commitment
from ._executive.executive import run_mission as run_mission
from ._executive.executive import run_mission_sync as run_mission_sync
from ._executive.executive import sequential_commitment as sequential_commitment
from ._executive.executive import stand_still as stand_still
from ._executive.executive import towards_p_star as towards_p_star
from ._executive.executive import towards_target_min as towards_target_min
from ._robot.faults import FaultPlan as FaultPlan
from ._robot.faults import FaultRule as FaultRule
from ._robot.faults import FaultyRobot as FaultyRobot
from ._robot.simulated import Robot as Robot
from ._robot.simulated import SimulatedRobot as SimulatedRobot
from ._planning.optimal import OptimalResult as OptimalResult
from ._planning.optimal import optimal_plan as optimal_plan
from ._planning.planner import AnytimePlanner as AnytimePlanner
from ._planning.predictor import DataSet as DataSet
from ._planning.predictor import KnnPredictor as KnnPredictor
from ._planning.predictor import default_predictor as default_predictor
from ._planning.report import CycleReport as CycleReport
from ._planning.report import Planner as Planner
from ._planning.report import PlanningEpisode as PlanningEpisode
from ._edges.scenario import ExecutiveSettings as ExecutiveSettings
from ._edges.scenario import PlannerSettings as PlannerSettings
from ._edges.scenario import Scenario as Scenario
from ._edges.scenario import load_scenario as load_scenario
from ._edges.scenario import parse_scenario as parse_scenario
from ._edges.scenario import scenario_schema as scenario_schema
from ._edges.trace import FileSink as FileSink
from ._edges.trace import MemorySink as MemorySink
from ._edges.trace import Trace as Trace
from ._edges.trace import TraceSink as TraceSink
from ._edges.trace import read_trace as read_trace
from ._model.world import Belief as Belief
from ._model.world import World as World

__version__ = "0.1.0"

__all__ = [
    "STRATEGIES",
    "AnytimePlanner",
    "Belief",
    "Classification",
    "ClockError",
    "Commitment",
    "Consistency",
    "CycleRecord",
    "CycleReport",
    "CycleView",
    "DataSet",
    "DataSetError",
    "DeadlockError",
    "Executive",
    "ExecutiveSettings",
    "FaultPlan",
    "FaultRule",
    "FaultyRobot",
    "FileSink",
    "Hold",
    "InjectedFault",
    "KnnPredictor",
    "LivelockError",
    "MemorySink",
    "Mission",
    "MissionError",
    "MissionResult",
    "MotionError",
    "Observation",
    "ObservationError",
    "OptimalResult",
    "PacexecError",
    "Planner",
    "PlannerError",
    "PlannerSettings",
    "PlanningEpisode",
    "Robot",
    "Scenario",
    "ScenarioError",
    "SimulatedRobot",
    "Strategy",
    "Trace",
    "TraceSink",
    "UnsupportedOnVirtualClock",
    "Verdict",
    "VirtualEventLoop",
    "World",
    "assess",
    "charge",
    "compute",
    "default_predictor",
    "free_commitment",
    "get_strategy",
    "hold",
    "is_virtual",
    "load_scenario",
    "optimal_plan",
    "paper_commitment",
    "parse_scenario",
    "read_trace",
    "run",
    "run_mission",
    "run_mission_sync",
    "scenario_schema",
    "sequential_commitment",
    "stand_still",
    "towards_p_star",
    "towards_target_min",
]
