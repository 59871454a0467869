"""pacexec: planning and acting in parallel for a mobile robot.

The method of Miura and Shirai (1998): an anytime planner narrows the feasible subgoal space
cycle by cycle while the robot keeps moving in ways every remaining candidate agrees with, and
the robot commits when more thinking costs more than it gains. Planner and motion run as asyncio
tasks; :class:`VirtualEventLoop` runs a mission in virtual time, deterministically.

Users import from ``pacexec``; every module whose name starts with an underscore is private.
The public names, by layer (each layer imports only from those above it in this list):

Clock (``pacexec._clock``; the low-level names also in :mod:`pacexec.lowlevel`)
    :func:`run`, :class:`VirtualEventLoop`, :func:`compute`, :func:`charge`, :func:`hold`,
    :class:`Hold`, :func:`is_virtual`
Model (``pacexec._model``)
    :class:`World`, :class:`Belief`, :data:`Classification`; the 2-D map (docs/model.md,
    section 8): :func:`load_map2d`, :class:`Map2D`, :class:`MapWorld` (the executive's world
    on a map, for one gate) and :class:`ThroughGate` (the goal reached through the gate)
Planning (``pacexec._planning``)
    :class:`AnytimePlanner`, :class:`SlicedPlanner` (a sliced first cycle, planning while
    acting), :class:`PlannerSettings`, :class:`KnnPredictor`,
    :class:`DataSet`, :func:`default_predictor`, :func:`optimal_plan`, :class:`OptimalResult`;
    in 2-D :func:`optimal_plan2d`, :class:`OptimalResult2D`, :func:`clairvoyant_bound`;
    the protocols :class:`Planner`, :class:`PlanningEpisode` and their :class:`CycleReport`;
    :class:`ForecastingEpisode`, an episode told the executive's :class:`Forecast`
Robot (``pacexec._robot``)
    the protocol :class:`Robot`, :class:`SimulatedRobot`, :class:`MapRobot` (on a 2-D map),
    :class:`IRSimRobot` (IR-SIM's differential drive on a map, the ``sim`` extra) and its
    :class:`DriveLimits`, :class:`FaultyRobot`,
    :class:`FaultPlan`, :class:`FaultRule`
Executive (``pacexec._executive``)
    :class:`Executive`, :class:`Strategy`, :data:`STRATEGIES`, :func:`get_strategy`,
    :func:`with_consistency`, :func:`consistency_name` and :data:`CONSISTENCY_NAMES` (the
    criteria by name); the
    criteria :class:`Consistency`, :class:`Commitment`, :func:`assess`, :class:`CycleView`,
    :class:`Verdict`, :func:`paper_commitment`, :func:`sequential_commitment`,
    :func:`free_commitment`, :func:`hiding_commitment`, :func:`goodwin_commitment`,
    :func:`towards_target_min`, :func:`stand_still`, :func:`towards_p_star`,
    :func:`towards_fp_star_goodwin`; criteria that choose their own target
    (:class:`TargetCriterion`): :class:`ExpectedGain`, :class:`Clusters`, :class:`Stand`; the
    results :class:`MissionResult`, :class:`Observation`,
    :class:`CycleRecord`; the :class:`EventSink` protocol its events go to
Edges (``pacexec._edges``)
    :class:`Scenario`, :func:`load_scenario`, :func:`parse_scenario`, :func:`scenario_schema`,
    :class:`ExecutiveSettings`, :class:`Mission`, :func:`run_mission`,
    :func:`run_mission_sync`, :class:`Trace` (an event sink) with :class:`TraceSink`,
    :class:`FileSink`, :class:`MemorySink`, :func:`read_trace`; :class:`LoggingSink` (events
    to stdlib logging) and :class:`Tee` (events to several sinks); the CLI
    (``python -m pacexec``)
Errors (``pacexec._errors``, below every layer)
    :class:`PacexecError` and its subclasses

Embedding pacexec in an asyncio program takes three pieces:

- a motion controller: a class with the five coroutines of :class:`Robot` (``position``,
  ``move_to``, ``stop``, ``arrived``, ``observe``); optionally an own :class:`Planner` and own
  criteria (:class:`Consistency`, :class:`Commitment`), combined in a :class:`Strategy`;
- ``result = await Executive(world, robot, planner, strategy, trace=trace).run()`` inside the
  program's running loop, on the wall clock or on the virtual one (:func:`run`);
- the :class:`MissionResult` it returns (``outcome``, ``cause``, times, observations) and the
  :class:`Trace` of its events, JSON lines in a :class:`TraceSink`.

The ``examples/`` folder shows each; :mod:`pacexec.testing` has the pytest marker and a
scripted planner.
"""

from __future__ import annotations

# Clock
from ._clock import Hold as Hold
from ._clock import VirtualEventLoop as VirtualEventLoop
from ._clock import charge as charge
from ._clock import compute as compute
from ._clock import hold as hold
from ._clock import is_virtual as is_virtual
from ._clock import run as run

# Edges
from ._edges.eventlog import LoggingSink as LoggingSink
from ._edges.eventlog import Tee as Tee
from ._edges.mission import Mission as Mission
from ._edges.mission import run_mission as run_mission
from ._edges.mission import run_mission_sync as run_mission_sync
from ._edges.scenario import ExecutiveSettings as ExecutiveSettings
from ._edges.scenario import Scenario as Scenario
from ._edges.scenario import load_scenario as load_scenario
from ._edges.scenario import parse_scenario as parse_scenario
from ._edges.scenario import scenario_schema as scenario_schema
from ._edges.trace import FileSink as FileSink
from ._edges.trace import MemorySink as MemorySink
from ._edges.trace import Trace as Trace
from ._edges.trace import TraceSink as TraceSink
from ._edges.trace import read_trace as read_trace

# Errors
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

# Executive
from ._executive import CONSISTENCY_NAMES as CONSISTENCY_NAMES
from ._executive import STRATEGIES as STRATEGIES
from ._executive import Clusters as Clusters
from ._executive import Commitment as Commitment
from ._executive import Consistency as Consistency
from ._executive import CycleRecord as CycleRecord
from ._executive import CycleView as CycleView
from ._executive import EventSink as EventSink
from ._executive import Executive as Executive
from ._executive import ExpectedGain as ExpectedGain
from ._executive import MissionResult as MissionResult
from ._executive import Observation as Observation
from ._executive import Stand as Stand
from ._executive import Strategy as Strategy
from ._executive import TargetCriterion as TargetCriterion
from ._executive import Verdict as Verdict
from ._executive import assess as assess
from ._executive import consistency_name as consistency_name
from ._executive import free_commitment as free_commitment
from ._executive import get_strategy as get_strategy
from ._executive import goodwin_commitment as goodwin_commitment
from ._executive import hiding_commitment as hiding_commitment
from ._executive import paper_commitment as paper_commitment
from ._executive import sequential_commitment as sequential_commitment
from ._executive import stand_still as stand_still
from ._executive import towards_fp_star_goodwin as towards_fp_star_goodwin
from ._executive import towards_p_star as towards_p_star
from ._executive import towards_target_min as towards_target_min
from ._executive import with_consistency as with_consistency

# Model
from ._model import Belief as Belief
from ._model import Classification as Classification
from ._model import World as World

# Model: the 2-D map
from ._model.map2d import Map2D as Map2D
from ._model.map2d import MapWorld as MapWorld
from ._model.map2d import ThroughGate as ThroughGate
from ._model.map2d import load_map2d as load_map2d

# Planning
from ._planning import AnytimePlanner as AnytimePlanner
from ._planning import CycleReport as CycleReport
from ._planning import DataSet as DataSet
from ._planning import Forecast as Forecast
from ._planning import ForecastingEpisode as ForecastingEpisode
from ._planning import KnnPredictor as KnnPredictor
from ._planning import Planner as Planner
from ._planning import PlannerSettings as PlannerSettings
from ._planning import PlanningEpisode as PlanningEpisode
from ._planning import SlicedPlanner as SlicedPlanner
from ._planning import default_predictor as default_predictor
from ._planning.optimal import OptimalResult as OptimalResult
from ._planning.optimal import optimal_plan as optimal_plan
from ._planning.optimal2d import OptimalResult2D as OptimalResult2D
from ._planning.optimal2d import clairvoyant_bound as clairvoyant_bound
from ._planning.optimal2d import optimal_plan2d as optimal_plan2d

# Robot
from ._robot import DriveLimits as DriveLimits
from ._robot import FaultPlan as FaultPlan
from ._robot import FaultRule as FaultRule
from ._robot import FaultyRobot as FaultyRobot
from ._robot import IRSimRobot as IRSimRobot
from ._robot import MapRobot as MapRobot
from ._robot import Robot as Robot
from ._robot import SimulatedRobot as SimulatedRobot

__version__ = "0.2.0"

__all__ = [
    "CONSISTENCY_NAMES",
    "STRATEGIES",
    "AnytimePlanner",
    "Belief",
    "Classification",
    "ClockError",
    "Clusters",
    "Commitment",
    "Consistency",
    "CycleRecord",
    "CycleReport",
    "CycleView",
    "DataSet",
    "DataSetError",
    "DeadlockError",
    "DriveLimits",
    "EventSink",
    "Executive",
    "ExecutiveSettings",
    "ExpectedGain",
    "FaultPlan",
    "FaultRule",
    "FaultyRobot",
    "FileSink",
    "Forecast",
    "ForecastingEpisode",
    "Hold",
    "IRSimRobot",
    "InjectedFault",
    "KnnPredictor",
    "LivelockError",
    "LoggingSink",
    "Map2D",
    "MapRobot",
    "MapWorld",
    "MemorySink",
    "Mission",
    "MissionError",
    "MissionResult",
    "MotionError",
    "Observation",
    "ObservationError",
    "OptimalResult",
    "OptimalResult2D",
    "PacexecError",
    "Planner",
    "PlannerError",
    "PlannerSettings",
    "PlanningEpisode",
    "Robot",
    "Scenario",
    "ScenarioError",
    "SimulatedRobot",
    "SlicedPlanner",
    "Stand",
    "Strategy",
    "TargetCriterion",
    "Tee",
    "ThroughGate",
    "Trace",
    "TraceSink",
    "UnsupportedOnVirtualClock",
    "Verdict",
    "VirtualEventLoop",
    "World",
    "assess",
    "charge",
    "clairvoyant_bound",
    "compute",
    "consistency_name",
    "default_predictor",
    "free_commitment",
    "get_strategy",
    "goodwin_commitment",
    "hiding_commitment",
    "hold",
    "is_virtual",
    "load_map2d",
    "load_scenario",
    "optimal_plan",
    "optimal_plan2d",
    "paper_commitment",
    "parse_scenario",
    "read_trace",
    "run",
    "run_mission",
    "run_mission_sync",
    "scenario_schema",
    "sequential_commitment",
    "stand_still",
    "towards_fp_star_goodwin",
    "towards_p_star",
    "towards_target_min",
    "with_consistency",
]
