"""Layer 4, the executive: schedules planning and action (docs/model.md §5).

It talks to the planner and the robot only through their protocols and emits events to an
:class:`EventSink`; it knows neither scenario files nor trace files.
"""

from .criteria import Commitment as Commitment
from .criteria import Consistency as Consistency
from .criteria import CycleView as CycleView
from .criteria import Verdict as Verdict
from .criteria import assess as assess
from .criteria import free_commitment as free_commitment
from .criteria import goodwin_commitment as goodwin_commitment
from .criteria import hiding_commitment as hiding_commitment
from .criteria import paper_commitment as paper_commitment
from .criteria import sequential_commitment as sequential_commitment
from .criteria import stand_still as stand_still
from .criteria import towards_fp_star_goodwin as towards_fp_star_goodwin
from .criteria import towards_p_star as towards_p_star
from .criteria import towards_target_min as towards_target_min
from .events import EventSink as EventSink
from .executive import Executive as Executive
from .executive import Fallback as Fallback
from .results import CycleRecord as CycleRecord
from .results import MissionResult as MissionResult
from .results import Observation as Observation
from .robot_calls import HALT_TIMEOUT as HALT_TIMEOUT
from .strategies import CONSISTENCY_NAMES as CONSISTENCY_NAMES
from .strategies import DEFAULT_STRATEGY as DEFAULT_STRATEGY
from .strategies import STRATEGIES as STRATEGIES
from .strategies import STRATEGY_NAMES as STRATEGY_NAMES
from .strategies import ConsistencyName as ConsistencyName
from .strategies import Strategy as Strategy
from .strategies import StrategyName as StrategyName
from .strategies import consistency_name as consistency_name
from .strategies import get_strategy as get_strategy
from .strategies import with_consistency as with_consistency
from .targeting import Clusters as Clusters
from .targeting import ExpectedGain as ExpectedGain
from .targeting import Stand as Stand
from .targeting import TargetCriterion as TargetCriterion
