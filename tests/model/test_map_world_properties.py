"""The strict criterion on the shipped maps, for random robot positions and random FSSs: the
target is consistent with every point of S, and no point much farther along the path towards
p* is (a brute-force walk along that path is the slow oracle)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from pacexec._model.map2d import MapWorld
from pacexec._model.map2d.world import CONSISTENCY_EPS, walk
from tests.maps import candidate_points, shipped_world

XY = tuple[float, float]
#: The oracle's step along the path [m], and so how close to its answer the target must be.
STEP = 0.05
#: The oracle tests with rounding's slack only: a prefix it finds consistent the criterion's
#: eps finds consistent too.
ORACLE_EPS = 1e-9


@st.composite
def situations(draw: st.DrawFn, name: str) -> tuple[MapWorld, XY, list[XY], XY, bool]:
    """A world, a robot position on a path between two key points, S and p* in S, hallway."""
    world = shipped_world(name)
    points = candidate_points(world)
    keys = [world.start_point(), *points]
    a = draw(st.sampled_from(keys))
    b = draw(st.sampled_from(keys))
    share = draw(st.floats(0.0, 1.0))
    length = world.distance(a, b)
    r = world.along(a, b, share * length, length) if length > 0 else a
    fss = draw(st.lists(st.sampled_from(points), min_size=1, max_size=6, unique=True))
    p_star = draw(st.sampled_from(fss))
    return world, r, fss, p_star, draw(st.booleans())


def members_of(world: MapWorld, fss: list[XY], hallway: bool) -> list[XY]:
    return [*fss, world.destination("detour")] if hallway else list(fss)


def oracle_reach(world: MapWorld, r: XY, members: list[XY], p_star: XY) -> float:
    """How far along the shortest path from r to p* every STEP-th point is consistent."""
    m = world.map2d
    line = m.path(r, p_star)
    total = world.distance(r, p_star)
    steps = np.arange(0.0, total, STEP)
    samples = np.asarray([walk(line, float(t)) for t in steps])
    found = [m.key_index(c) for c in members]
    rows = [i for i in found if i is not None]
    assert len(rows) == len(members)  # FSS points and the goal are key points
    to_members = m.key_distances(samples, rows)
    from_r = m.key_distances(np.asarray([r]), rows)[0]
    ok = np.all(steps[:, None] + to_members <= from_r[None, :] + ORACLE_EPS, axis=1)
    failing = np.flatnonzero(~ok)
    return float(steps[-1] if len(failing) == 0 else steps[failing[0] - 1])


def check(situation: tuple[MapWorld, XY, list[XY], XY, bool]) -> None:
    world, r, fss, p_star, hallway = situation
    members = members_of(world, fss, hallway)
    target = world.consistent_target(r, fss, p_star, hallway=hallway)
    d = world.map2d.distance
    reach = d(r, target)

    slack = [d(r, target) + d(target, c) - d(r, c) for c in members]
    assert max(slack) <= CONSISTENCY_EPS
    assert oracle_reach(world, r, members, p_star) - 1e-6 <= reach
    assert reach <= oracle_reach(world, r, members, p_star) + STEP + 1e-6


class TestTheTargetOnRandomSituations:
    @settings(max_examples=40, deadline=None)
    @given(situations("office"))
    def test_in_the_office(self, situation: tuple[MapWorld, XY, list[XY], XY, bool]) -> None:
        check(situation)

    @settings(max_examples=40, deadline=None)
    @given(situations("corner"))
    def test_round_the_corner(self, situation: tuple[MapWorld, XY, list[XY], XY, bool]) -> None:
        check(situation)
