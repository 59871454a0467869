"""Helpers of the tests of the sliced first cycle and its preparations (model page, section 7)."""

from __future__ import annotations

import asyncio
from pathlib import Path

from scipy.special import ndtri

from pacexec import load_scenario
from pacexec._clock import run
from pacexec._executive import assess
from pacexec._model import Belief, World
from pacexec._planning.hiding.slicing import Guess, SlicedEpisode, SlicedPlanner
from pacexec._planning.planner import AnytimeEpisode, AnytimePlanner
from pacexec._planning.report import CycleReport

ROOT = Path(__file__).resolve().parent.parent.parent
# The paper's corridor with its forced look (scenarios/p040.yaml: detour_now false): the
# mechanics of slicing, preparing and hiding are about plans that look.
DEFAULT = load_scenario(ROOT / "scenarios" / "p040.yaml")
SETTINGS = DEFAULT.planner
GRID = SETTINGS.grid(DEFAULT.world)
EPS = 1e-9


def belief_at(world: World, p: float, sigma: float) -> Belief:
    return Belief(world.robot_width + sigma * float(ndtri(p)), sigma)


def whole_cycle(
    world: World, origin: float, belief: Belief
) -> tuple[CycleReport, CycleReport | None, AnytimeEpisode, float]:
    """Cycle 0 and cycle 1 of the unsliced planner, and the clock after cycle 0."""

    async def main() -> tuple[CycleReport, CycleReport | None, AnytimeEpisode, float]:
        ep = AnytimePlanner(world, settings=SETTINGS).episode(origin, belief)
        first = await ep.__anext__()
        t = asyncio.get_running_loop().time()
        second = None if first.exhausted else await ep.__anext__()
        return first, second, ep, t

    return run(main())


def sliced_cycle(
    world: World,
    origin: float,
    belief: Belief,
    *,
    hint: float | None = None,
    guess: Guess = "coarse",
    advance: bool = False,
) -> tuple[list[CycleReport], CycleReport | None, SlicedEpisode, float, list[float]]:
    """Every slice of cycle 0 (robot standing, or advancing to target_min at v_max), the last
    report of the cycle after, the clock at the end of cycle 0 and the robot's positions."""

    async def main() -> tuple[
        list[CycleReport], CycleReport | None, SlicedEpisode, float, list[float]
    ]:
        loop = asyncio.get_running_loop()
        planner = SlicedPlanner(world, settings=SETTINGS, guess=guess)
        ep = planner.episode(origin, belief, hint=hint)
        slices: list[CycleReport] = []
        x = origin
        positions = [x]
        last_t = loop.time()
        while True:
            report = await ep.__anext__()
            now = loop.time()
            if advance and slices:
                # during the slice the robot drove towards the previous report's target_min
                target = assess(slices[-1], x, world).target_min
                x = min(target, x + world.v_max * (now - last_t))
                ep.robot_moved(x)
            last_t = now
            positions.append(x)
            slices.append(report)
            if report.pending == 0:
                break
        t = loop.time()
        after = None
        if not report.exhausted:  # the refinement cycle that follows, to its last slice
            after = await ep.__anext__()
            while after.pending > 0:
                after = await ep.__anext__()
        return slices, after, ep, t, positions

    return run(main())


CASES = [
    (p, sigma, origin)
    for p in (0.05, 0.2, 0.4, 0.7, 0.95)
    for sigma, origin in ((0.2, 0.0), (0.08, 5.0), (0.03, 8.0))
]
