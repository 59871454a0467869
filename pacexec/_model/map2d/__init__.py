"""The 2-D map (the paper's Fig. 1): geometry, shortest paths, vision, candidates.

Pure numpy/scipy/shapely, no asyncio, no pydantic. A world over a 2-D map is built on
:class:`Map2D`; belief updates and classification are the 1-D world's, per gate.

- :func:`load_map2d` (a ``world2d:`` dict) or :func:`build_map2d` (a :class:`MapSpec`) builds
  and checks a map once; bad maps raise :class:`~pacexec._errors.ScenarioError` naming the field.
- :class:`Map2D` answers distances and polylines (``distance``, ``distances``, ``path``), costs
  in seconds (``pass_cost``, ``detour_cost``, ``route_cost`` with a set of gates open), routes
  with their polylines (``route``, ``route_to``, ``pass_route``), vision (``visible``,
  ``noise``), and holds the candidates, the observations and the distance table.
- :class:`MapWorld` is the executive's world on a map (a ``WorldModel[tuple[float, float]]``
  for one of its gates, with section 8's strict consistency criterion); its gate's route ends
  at a :class:`ThroughGate`.
"""

from .build import build_map2d as build_map2d
from .build import load_map2d as load_map2d
from .model import POSITION_TOLERANCE as POSITION_TOLERANCE
from .model import Gate as Gate
from .model import GateRef as GateRef
from .model import Map2D as Map2D
from .model import Observations as Observations
from .model import Route as Route
from .spec import DEFAULT_SPACING as DEFAULT_SPACING
from .spec import MAP_FIELDS as MAP_FIELDS
from .spec import GateSpec as GateSpec
from .spec import MapSpec as MapSpec
from .spec import VisionSpec as VisionSpec
from .spec import map_spec_from_dict as map_spec_from_dict
from .world import XY as XY
from .world import MapWorld as MapWorld
from .world import ThroughGate as ThroughGate
