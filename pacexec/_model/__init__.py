"""Layer 2, the model: the gate world, beliefs, vision, classification and costs.

Pure numpy/scipy, no asyncio; nothing here knows how a planner discretises the problem.
"""

from .belief import Belief as Belief
from .belief import check_belief as check_belief
from .belief import posterior as posterior
from .belief import prob_passable as prob_passable
from .classification import Classification as Classification
from .classification import classify as classify
from .world import MAX_SECONDS as MAX_SECONDS
from .world import POSITION_TOLERANCE as POSITION_TOLERANCE
from .world import Outcomes as Outcomes
from .world import World as World
from .world import check_on_corridor as check_on_corridor
from .world import check_vision_on_grid as check_vision_on_grid
from .world import detour_cost as detour_cost
from .world import detour_destination as detour_destination
from .world import feasible_cost as feasible_cost
from .world import gate_destination as gate_destination
from .world import improvement_upper_bound as improvement_upper_bound
from .world import look_cost as look_cost
from .world import outcomes as outcomes
from .world import pass_cost as pass_cost
from .world import vision_sigma as vision_sigma
