"""Layer 3, planning: the anytime planner (and its sliced variant, docs/model.md section 7), its
plan trees, the learned improvement predictor, the optimal reference, and the report protocol
the executive reads.

A planner is async only at its seam: it awaits once per cycle (charging the cycle's compute
time to the clock) and yields a :class:`CycleReport`.
"""

from .hiding.slicing import SlicedEpisode as SlicedEpisode
from .hiding.slicing import SlicedPlanner as SlicedPlanner
from .learning.shipped import default_predictor as default_predictor
from .planner import AnytimeEpisode as AnytimeEpisode
from .planner import AnytimePlanner as AnytimePlanner
from .planner import CandidateState as CandidateState
from .planner import run_to_exhaustion as run_to_exhaustion
from .plans.forest import Plan as Plan
from .plans.forest import PlanForest as PlanForest
from .predictor import DataSet as DataSet
from .predictor import ImprovementPredictor as ImprovementPredictor
from .predictor import KnnPredictor as KnnPredictor
from .predictor import UpperBoundPredictor as UpperBoundPredictor
from .report import CycleReport as CycleReport
from .report import Forecast as Forecast
from .report import ForecastingEpisode as ForecastingEpisode
from .report import Planner as Planner
from .report import PlanningEpisode as PlanningEpisode
from .scripted import ScriptedEpisode as ScriptedEpisode
from .scripted import ScriptedPlanner as ScriptedPlanner
from .scripted import cycle_report as cycle_report
from .settings import TIMINGS as TIMINGS
from .settings import PlannerSettings as PlannerSettings
from .settings import Timing as Timing
