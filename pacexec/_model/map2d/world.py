"""The executive's world on a 2-D map: :class:`MapWorld`, a ``WorldModel[tuple[float, float]]``.

Everything the executive and its criteria know of a world (:mod:`pacexec._model.space`),
answered from a built :class:`~.model.Map2D` for one of its gates (docs/model.md, section 8):

- points are ``(x, y)`` pairs of floats [m] (hashable, as the trace writes them: ``[x, y]``);
- ``distance`` is d in free space with every gate closed, the shortest polyline's length
  (:meth:`Map2D.path`), and ``along`` walks that polyline;
- a look from q at the gate has noise s_j(q) (inf where q does not see it), and is exact at the
  gate's entry e_j, the feasible plan's observation point;
- the hallway ends at the goal (``destination("detour")``, a plain pair): d(q, goal) with every
  gate closed is section 8's detour(q) * v_max;
- **the gate's route** ends at the goal too, but reached through the gap: passing the gate is a
  route of its own, not a shortest path with the gate closed. ``destination("gate")`` is
  therefore a :class:`ThroughGate`, a pair equal to the goal (so ``==``, hashing and the trace
  see the goal) that marks the way there: ``distance(q, ThroughGate)`` is
  d(q, e_j) + |e_j o_j| + d(o_j, goal), section 8's pass cost times v_max, and ``along`` and
  :meth:`MapWorld.path` follow that route (entry, through the gap, exit, goal). The executive
  drives to ``destination("gate")`` only from where a look said "passable", on the start's side
  of the gate, so the route is always taken from there. A robot on a map follows
  :meth:`MapWorld.path` to its target and reports the target it was given on arrival (the
  simulated one, :class:`~pacexec._robot.map_robot.MapRobot`, does), so the executive's books
  count the route it took;
- nothing is ever passed ("behind" has no meaning on a map), and the consistency criterion is
  section 8's strict one (:meth:`MapWorld.consistent_target`).

**One gate.** A map may have several gates; a :class:`MapWorld` plans for one of them (the
first unless told), and treats every other gate as closed: the hallway and the gate's route
never cross them. Several gates in one world (section 8's best order of exact looks) are not
supported yet: asking for them raises ``NotImplementedError``.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..limits import finite_number
from ..space import Route
from ..world import Belief
from .candidates import MapSpace, map_space
from .model import POSITION_TOLERANCE, GateRef, Map2D

__all__ = ["CONSISTENCY_EPS", "XY", "MapWorld", "ThroughGate", "walk"]

FloatArray = NDArray[np.float64]

XY = tuple[float, float]
"""A point of a map [m]."""

#: Section 8's eps [m]: m is consistent with c when d(r, m) + d(m, c) <= d(r, c) + eps.
CONSISTENCY_EPS = 1e-6


class ThroughGate(tuple[float, float]):
    """The goal reached through the world's gate: equal to the goal as a pair, it marks the
    target of a move as the gate's route (entry, gap, exit, goal; see the module)."""

    __slots__ = ()

    def __new__(cls, goal: XY) -> ThroughGate:
        return super().__new__(cls, (float(goal[0]), float(goal[1])))

    def __repr__(self) -> str:
        return f"ThroughGate({self[0]!r}, {self[1]!r})"


class MapWorld:
    """A :class:`~pacexec._model.space.WorldModel` over ``map2d`` for the gate ``gate`` (index
    or name; the first by default). See the module's docstring for its conventions."""

    __slots__ = ("_detour_now", "_entry", "_gate", "_goal", "_map", "_space")

    def __init__(
        self, map2d: Map2D, gate: GateRef | Collection[GateRef] = 0, *, detour_now: bool = True
    ) -> None:
        if isinstance(gate, Collection) and not isinstance(gate, str):
            gates = list(gate)
            if len(gates) != 1:
                raise NotImplementedError(
                    f"a MapWorld plans for one gate; got {len(gates)} ({gates!r}): several "
                    "gates in one world (section 8's best order of exact looks) are not "
                    "supported yet"
                )
            gate = gates[0]
        self._map = map2d
        self._gate = map2d.gate_index(gate)
        self._goal = _pair(map2d.goal)
        self._entry = _pair(map2d.gates[self._gate].entry)
        self._detour_now = bool(detour_now)
        self._space: MapSpace | None = None

    @property
    def map2d(self) -> Map2D:
        """The built map."""
        return self._map

    @property
    def gate(self) -> int:
        """The index of the gate this world plans for (the map's gate order)."""
        return self._gate

    def __repr__(self) -> str:
        return f"MapWorld({self.map2d!r}, gate={self.map2d.gates[self.gate].name!r})"

    # -- the world's constants -------------------------------------------------------------

    @property
    def detour_now(self) -> bool:
        """A plan may take the hallway where the robot stands (docs/model.md, section 10)."""
        return self._detour_now

    def candidate_space(self, count: int) -> MapSpace:
        """The planner's candidates: the looks at this world's gate (the map's lattice, so
        ``count``, the corridor's grid size, plays no part; :mod:`.candidates`)."""
        if self._space is None:
            self._space = map_space(self._map, self._gate)
        return self._space

    @property
    def v_max(self) -> float:
        """The robot's top speed [m/s]."""
        return self.map2d.spec.v_max

    @property
    def t_obs(self) -> float:
        """The time of one observation [s]."""
        return self.map2d.spec.t_obs

    @property
    def robot_width(self) -> float:
        """W [m]: the robot is a disc of this diameter; it passes the gate iff w > W."""
        return self.map2d.spec.robot_width

    @property
    def k(self) -> float:
        """The confidence multiplier of the classification."""
        return self.map2d.spec.k

    @property
    def prior(self) -> Belief:
        """The gate's prior N(mu0, sigma0^2)."""
        mu0, sigma0 = self.map2d.prior(self.gate)
        return Belief(mu0, sigma0)

    # -- points ------------------------------------------------------------------------------

    def as_point(self, value: object) -> XY | None:
        """``value`` as a pair of finite floats (a :class:`ThroughGate` stays one), or None."""
        if isinstance(value, ThroughGate):
            return value
        if isinstance(value, str | bytes) or not isinstance(value, Sequence | np.ndarray):
            return None
        if len(value) != 2:
            return None
        x, y = (finite_number(v) for v in value)
        return None if x is None or y is None else (x, y)

    def start_point(self) -> XY:
        """Where the robot starts."""
        return _pair(self.map2d.start)

    def exact_point(self) -> XY:
        """The gate's entry e_j: a look there is exact (within d_exact of the midpoint)."""
        return self._entry

    def destination(self, route: Route) -> XY:
        """The goal: by the hallway a plain pair, through the gate a :class:`ThroughGate`."""
        return ThroughGate(self._goal) if route == "gate" else self._goal

    def noise(self, point: XY) -> float:
        """s_j(q) [m] of a look at the gate from ``point``; inf where it does not see it."""
        return float(self.map2d.noise(_plain(point), self.gate)[0])

    def same_point(self, a: XY, b: XY) -> bool:
        """Within the map's position tolerance."""
        return math.hypot(b[0] - a[0], b[1] - a[1]) <= POSITION_TOLERANCE

    def passed(self, position: XY, point: XY) -> bool:
        """Never: on a map nothing lies behind the robot."""
        return False

    # -- paths -------------------------------------------------------------------------------

    def distance(self, a: XY, b: XY) -> float:
        """d(a, b) with every gate closed; to a :class:`ThroughGate`, the gate's route."""
        if isinstance(b, ThroughGate) and not isinstance(a, ThroughGate):
            return self._pass_length(a)
        return self.map2d.distance(_plain(a), _plain(b))

    def distances(self, sources: Sequence[XY], targets: Sequence[XY]) -> FloatArray:
        """(N, M): d(p, q) for every source p and target q, every gate closed (one vectorised
        query: the map's tables where the targets are key points)."""
        if not sources or not targets:
            return np.zeros((len(sources), len(targets)))
        return self.map2d.distances(
            np.asarray([_plain_pair(p) for p in sources], dtype=np.float64),
            np.asarray([_plain_pair(q) for q in targets], dtype=np.float64),
        )

    def path(self, a: XY, b: XY) -> FloatArray:
        """The polyline (k, 2) from ``a`` to ``b`` whose length is :meth:`distance`."""
        if isinstance(b, ThroughGate) and not isinstance(a, ThroughGate):
            return self.map2d.pass_route(_plain(a), self.gate).polyline
        return self.map2d.path(_plain(a), _plain(b))

    def along(self, a: XY, b: XY, done: float, total: float) -> XY:
        """The point ``done / total`` of the way along :meth:`path` from ``a`` to ``b``."""
        if total <= 0.0 or done <= 0.0:
            return a
        if done >= total:
            return b
        polyline = self.path(a, b)
        return walk(polyline, _length(polyline) * done / total)

    def _pass_length(self, a: XY) -> float:
        m = self.map2d
        g = m.gates[self.gate]
        exit_to_goal = float(m.table[m.exit_indices[self.gate], m.goal_index])
        return m.distance(_plain(a), g.entry) + g.crossing + exit_to_goal

    # -- the strict consistency criterion (section 8) ----------------------------------------

    def consistent_target(
        self,
        position: XY,
        points: Sequence[XY],
        towards: XY | None,
        *,
        hallway: bool = False,
        regret: float = 0.0,
    ) -> XY:
        """The consistent point farthest from ``position`` along the shortest path towards
        ``towards`` (else towards the nearest of ``points``); ``position`` when there is none.

        S is ``points``, and with ``hallway`` the hallway from ``position`` (its direction is
        the shortest path to the goal with every gate closed, so the goal joins S). m is
        consistent when d(r, m) + d(m, c) <= d(r, c) + eps for every c in S.

        Why one path and a few points of it suffice: on a shortest path g from r,
        parametrised by its length t, f_c(t) = t + d(g(t), c) - d(r, c) starts at 0 and never
        decreases (for t1 < t2, d(g(t1), c) <= (t2 - t1) + d(g(t2), c)), so the points of g
        consistent with c are a prefix of it, and so are those consistent with all of S. With
        eps = 0 the prefix ends where some c's shortest path leaves g, and a shortest path
        turns only at a reflex vertex of free space or ends at c: the prefix ends at a bend of
        g, at a vertex of the visibility graph that g runs through, or at a member of S on g.
        Those break points are tested in one vectorised query (the map's tables give d to
        every member), and the target is the last of the consistent ones before the first
        that fails. eps absorbs rounding only: the target is that break point, not a point up
        to eps / (1 - cos theta) past it where a slightly different heading would still pass
        the test (on the corridor drawn in 2-D the target is the nearest point exactly, as in
        1-D).

        With ``regret`` > 0 m qualifies when d(r, m) + d(m, c) - d(r, c) <= regret for every c
        (the bounded-regret criterion). The same monotonicity makes the qualifying points a
        prefix of the path; it may end inside a segment, so the first break point that fails
        is found as above and the end is bisected between it and the one before (to 1e-6 of
        the segment).
        """
        members = [_plain_pair(c) for c in points]
        given = [*points, self._goal] if hallway else list(points)
        if hallway:
            members.append(self._goal)
        if not members:
            return position
        r = _plain(position)
        slack = _Slack(self.map2d, r, np.asarray(members, dtype=np.float64))
        if not np.all(np.isfinite(slack.from_r)):
            return position  # a point no path reaches: no motion is on the way to it
        nearest = members[int(np.argmin(slack.from_r))]
        aim = nearest if towards is None else _plain_pair(towards)
        if math.dist(aim, position) <= POSITION_TOLERANCE:
            return position
        polyline = self.map2d.path(r, aim)
        breaks = _break_points(polyline, given, slack.members, self.map2d.graph.vertices)
        arcs = np.asarray([arc for arc, _ in breaks], dtype=np.float64)
        spots = np.asarray([_plain_pair(point) for _, point in breaks], dtype=np.float64)
        if regret > 0.0:
            end = _regret_end_of(polyline, breaks, arcs, slack, regret=regret)
            if end is None:
                return position
            return next((c for c in given if self.same_point(c, end)), end)
        ok = slack.consistent(spots, arcs)
        failing = np.flatnonzero(~ok)
        last = len(breaks) - 1 if len(failing) == 0 else int(failing[0]) - 1
        if last <= 0 or arcs[last] <= POSITION_TOLERANCE:
            return position  # r itself (the first break point) is always consistent
        target = breaks[last][1]
        # a point of S is returned as given (the executive compares it with the FSS's points)
        return next((c for c in given if self.same_point(c, target)), target)


def _regret_end_of(
    polyline: FloatArray,
    breaks: list[tuple[float, XY]],
    arcs: FloatArray,
    slack: _Slack,
    *,
    regret: float,
) -> XY | None:
    """Where the points of ``polyline`` whose extra path is at most ``regret`` end; None when
    that is its start (module: :meth:`MapWorld.consistent_target`)."""
    allowed = regret + CONSISTENCY_EPS
    spots = np.asarray([_plain_pair(point) for _, point in breaks], dtype=np.float64)
    failing = np.flatnonzero(slack.extra(spots, arcs) > allowed)
    if len(failing) == 0:
        return breaks[-1][1]
    k = int(failing[0])
    if k == 0:
        return None
    low, high = float(arcs[k - 1]), float(arcs[k])
    for _ in range(20):  # the extra path never falls along the path: bisect its crossing
        middle = 0.5 * (low + high)
        spot = np.asarray([walk(polyline, middle)], dtype=np.float64)
        if slack.extra(spot, np.asarray([middle]))[0] <= allowed:
            low = middle
        else:
            high = middle
    if low <= POSITION_TOLERANCE:
        return None
    return breaks[k - 1][1] if low == float(arcs[k - 1]) else walk(polyline, low)


def _break_points(
    polyline: FloatArray, given: Sequence[XY], members: FloatArray, vertices: FloatArray
) -> list[tuple[float, XY]]:
    """The points of ``polyline`` where a consistent prefix may end, with their distance along
    it, in order: its bends, the members of S on it (as given), the graph's vertices on it."""
    lengths = _segment_lengths(polyline)
    arcs = np.concatenate([[0.0], np.cumsum(lengths)])
    found: list[tuple[float, int, XY]] = [
        (float(arc), 1, _pair(p)) for arc, p in zip(arcs, polyline, strict=True)
    ]
    for arc, i in zip(*_on_polyline(polyline, arcs, members), strict=True):
        found.append((arc, 0, given[i]))  # a member before a bend at the same place
    for arc, i in zip(*_on_polyline(polyline, arcs, vertices), strict=True):
        found.append((arc, 2, _pair(vertices[i])))
    found.sort(key=lambda item: (item[0], item[1]))
    return [(arc, point) for arc, _, point in found]


def _on_polyline(
    polyline: FloatArray, arcs: FloatArray, points: FloatArray
) -> tuple[list[float], list[int]]:
    """The points that lie on ``polyline`` (within the position tolerance): their distance
    along it (the first time it gets there) and their index."""
    if len(polyline) < 2 or len(points) == 0:
        return [], []
    a, b = polyline[:-1], polyline[1:]
    step = b - a
    length2 = np.einsum("ij,ij->i", step, step)
    offset = points[:, None, :] - a[None, :, :]
    share = np.einsum("nki,ki->nk", offset, step) / np.where(length2 > 0.0, length2, 1.0)
    share = np.clip(share, 0.0, 1.0)
    foot = a[None, :, :] + share[:, :, None] * step[None, :, :]
    gap = np.hypot(*(points[:, None, :] - foot).transpose(2, 0, 1))
    near = gap <= POSITION_TOLERANCE
    hits = np.flatnonzero(near.any(axis=1))
    first = np.argmax(near[hits], axis=1)
    along = arcs[first] + share[hits, first] * np.sqrt(length2[first])
    return [float(x) for x in along], [int(i) for i in hits]


class _Slack:
    """The distances d(q, c) from query points q to the members c of S, reading the map's
    tables where it can, and the test of f_c <= eps built on them."""

    def __init__(self, map2d: Map2D, r: FloatArray, members: FloatArray) -> None:
        self.map2d = map2d
        self.members = members
        rows = [map2d.key_index(c) for c in members]
        self._columns = None if any(i is None for i in rows) else np.asarray(rows, dtype=np.intp)
        # d(r, c) by the same arithmetic as every probe, so that f_c(0) is 0 to the bit.
        self.from_r: FloatArray = self.to_members(r[None, :])[0]

    def to_members(self, queries: FloatArray) -> FloatArray:
        if self._columns is not None:
            return self.map2d.key_distances(queries, self._columns)
        return self.map2d.distances(queries, self.members)

    def extra(self, queries: FloatArray, travelled: FloatArray) -> FloatArray:
        """The largest extra path d(r, q) + d(q, c) - d(r, c) over the members, for each query
        point ``travelled`` metres from r along a shortest path."""
        total = travelled[:, None] + self.to_members(queries)
        return np.asarray(np.max(total - self.from_r[None, :], axis=1), dtype=np.float64)

    def consistent(self, queries: FloatArray, travelled: FloatArray) -> NDArray[np.bool_]:
        """Whether each query point, ``travelled`` metres from r along the path, is consistent
        with every member."""
        total = travelled[:, None] + self.to_members(queries)
        return np.asarray(np.all(total <= self.from_r[None, :] + CONSISTENCY_EPS, axis=1))


def walk(polyline: ArrayLike, distance: float) -> XY:
    """The point ``distance`` metres along ``polyline`` (clamped to its ends)."""
    line = np.asarray(polyline, dtype=np.float64)
    lengths = _segment_lengths(line)
    if distance <= 0.0 or len(line) == 1:
        return _pair(line[0])
    remaining = distance
    for i, length in enumerate(lengths):
        if remaining < length:
            a, b = line[i], line[i + 1]
            f = remaining / length
            return (float(a[0] + (b[0] - a[0]) * f), float(a[1] + (b[1] - a[1]) * f))
        remaining -= length
    return _pair(line[-1])


def _segment_lengths(polyline: FloatArray) -> FloatArray:
    return np.asarray(np.hypot(*np.diff(polyline, axis=0).T), dtype=np.float64).reshape(-1)


def _length(polyline: FloatArray) -> float:
    return float(np.sum(_segment_lengths(polyline)))


def _pair(point: ArrayLike) -> XY:
    x, y = np.asarray(point, dtype=np.float64).reshape(2)
    return (float(x), float(y))


def _plain_pair(point: XY) -> XY:
    return (float(point[0]), float(point[1]))


def _plain(point: XY) -> FloatArray:
    return np.asarray((point[0], point[1]), dtype=np.float64)
