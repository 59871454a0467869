"""The learning phase: build the improvement data set by solving planning problems.

For every scenario of a :class:`LearnGrid` (the product of its prior probabilities, prior
standard deviations, vision coefficients, geometries and start positions; every other world
parameter at its default) the plan trees of all candidate first observation points are refined
until no open node is left (or ``max_steps``), and every expanded node is recorded: its
dC_ub, its sigma^2 (the variance s1^2 of its belief), its p(b) and the actual one-step
improvement of expanding it. Each scenario keeps a seeded random sample of at most
``nodes_per_scenario`` nodes; the pooled nodes are then thinned, again seeded, to at most
``nodes_per_set`` per p(b) set, which keeps the shipped file small.

Scenarios are solved in parallel with :class:`concurrent.futures.ProcessPoolExecutor` (every
core by default, the ``spawn`` start method); each scenario's sample is seeded by
(``seed``, scenario index) and results are gathered in scenario order, so the data set is the
same for any number of workers. Progress goes to stderr.

The same pipeline learns on a family of 2-D maps (:class:`.family2d.MapFamily`): any
:class:`LearnFamily` (its planner settings, its sampling parameters and its scenarios, each a
picklable :class:`LearnScenario` that builds its world, its origin and the time scale its
nodes are recorded in) goes through :func:`collect`, :func:`thin` and :func:`learn`.

``python -m pacexec learn --out FILE [--quick] [--workers N] [SCENARIO ...]`` calls
:func:`learn_main`.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from ..._model.candidates import PlanningWorld
from ..plans.forest import PlanForest
from ..predictor import N_P_BINS, DataSet, p_bin
from ..settings import PlannerSettings
from .grid import DEFAULT_GRID, QUICK_GRID, CorridorScenario, LearnGrid

__all__ = [
    "DEFAULT_GRID",
    "QUICK_GRID",
    "CorridorScenario",
    "LearnFamily",
    "LearnGrid",
    "LearnScenario",
    "collect",
    "learn",
    "learn_main",
    "solve_scenario",
    "thin",
]


class LearnScenario(Protocol):
    """One planning problem to learn from, picklable (a worker process builds it)."""

    def build(self) -> tuple[PlanningWorld[Any], Any, float]:
        """(world, origin, time scale: the nodes' dC_ub and improvement are divided by it)."""
        ...


class LearnFamily(Protocol):
    """The scenarios a learning run solves and how their nodes are sampled
    (:class:`LearnGrid`, :class:`.family2d.MapFamily`)."""

    @property
    def settings(self) -> PlannerSettings: ...
    @property
    def max_steps(self) -> int: ...
    @property
    def nodes_per_scenario(self) -> int: ...
    @property
    def nodes_per_set(self) -> int: ...
    @property
    def seed(self) -> int: ...
    def to_dict(self) -> dict[str, Any]: ...
    def scenarios(self) -> Sequence[LearnScenario]: ...


def solve_scenario(
    world: PlanningWorld[Any],
    origin: Any,
    grid: LearnFamily,
    index: int,
    *,
    time_scale: float = 1.0,
) -> DataSet:
    """Refine every candidate of one scenario to exhaustion; a seeded sample of its nodes,
    dC_ub and improvement divided by ``time_scale``."""
    forest = PlanForest(world, origin, world.prior, settings=grid.settings, archive=False)
    parts: list[DataSet] = []
    for _ in range(grid.max_steps):
        if forest.open_counts().sum() == 0:
            break
        rec = forest.expand()
        if time_scale == 1.0:
            parts.append(DataSet(rec.dc_ub, rec.sigma2, rec.p, rec.improvement))
        else:
            parts.append(
                DataSet(rec.dc_ub / time_scale, rec.sigma2, rec.p, rec.improvement / time_scale)
            )
    nodes = DataSet.concat(parts, {})
    if len(nodes) > grid.nodes_per_scenario:
        rng = np.random.default_rng([grid.seed, index])
        keep = np.sort(rng.choice(len(nodes), grid.nodes_per_scenario, replace=False))
        nodes = nodes.subset(keep)
    return nodes


def _solve(args: tuple[LearnScenario, LearnFamily, int]) -> DataSet:
    scenario, grid, index = args
    world, origin, scale = scenario.build()
    return solve_scenario(world, origin, grid, index, time_scale=scale)


def collect(
    grid: LearnFamily,
    *,
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> list[DataSet]:
    """The sampled nodes of every scenario of ``grid``, in scenario order.

    ``workers`` processes (default: every core; 1 solves in this process); ``progress`` is
    called with (done, total) after each scenario.
    """
    jobs = [(scenario, grid, i) for i, scenario in enumerate(grid.scenarios())]
    total = len(jobs)
    n_workers = (os.cpu_count() or 1) if workers is None else workers
    if n_workers < 1:
        raise ValueError(f"workers must be at least 1; got {n_workers}")
    results: list[DataSet] = []

    def gather(it: Iterator[DataSet]) -> None:
        for done, result in enumerate(it, 1):
            results.append(result)
            if progress is not None:
                progress(done, total)

    if n_workers == 1 or total <= 1:
        gather(map(_solve, jobs))
    else:
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=min(n_workers, total), mp_context=ctx) as pool:
            chunk = max(1, total // (8 * n_workers))
            gather(pool.map(_solve, jobs, chunksize=chunk))
    return results


def thin(nodes: DataSet, grid: LearnFamily) -> DataSet:
    """At most ``grid.nodes_per_set`` nodes per p(b) set, a seeded sample, order kept."""
    rng = np.random.default_rng(grid.seed)
    bins = p_bin(nodes.p)
    keep: list[np.ndarray[Any, np.dtype[np.intp]]] = []
    for b in range(N_P_BINS):
        rows = np.flatnonzero(bins == b)
        if rows.size > grid.nodes_per_set:
            rows = rng.choice(rows, grid.nodes_per_set, replace=False)
        keep.append(rows)
    return nodes.subset(np.sort(np.concatenate(keep)))


def learn(
    grid: LearnFamily = DEFAULT_GRID,
    *,
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> DataSet:
    """Build the data set of ``grid`` (see the module docstring)."""
    nodes = DataSet.concat(collect(grid, workers=workers, progress=progress), grid.to_dict())
    return thin(nodes, grid)


def _stderr_progress(done: int, total: int) -> None:
    step = max(1, total // 20)
    if done == total or done % step == 0:
        print(f"learn: {done}/{total} scenarios solved", file=sys.stderr, flush=True)


def learn_main(
    out: Path,
    *,
    quick: bool = False,
    workers: int | None = None,
    family: LearnFamily | None = None,
) -> int:
    """``python -m pacexec learn --out FILE [--quick] [--workers N] [SCENARIO ...]``: build
    and save a data set.

    Solves ``family`` (a :class:`.family2d.MapFamily`, the command line's maps), or else
    :data:`DEFAULT_GRID` (:data:`QUICK_GRID` with ``quick``), on ``workers`` processes (default
    every core), showing progress on stderr, and writes the data set to ``out``. Returns the
    exit status (0, or 1 when the file cannot be written).
    """
    grid: LearnFamily = family if family is not None else QUICK_GRID if quick else DEFAULT_GRID
    n = len(grid.scenarios())
    print(f"learn: solving {n} scenarios", file=sys.stderr, flush=True)
    data = learn(grid, workers=workers, progress=_stderr_progress)
    try:
        data.save(out)
    except OSError as exc:
        print(f"learn: cannot write {out}: {exc}", file=sys.stderr)
        return 1
    counts = np.bincount(p_bin(data.p), minlength=N_P_BINS)
    print(
        f"learn: wrote {len(data)} nodes to {out} (per p(b) set: {counts.tolist()})",
        file=sys.stderr,
    )
    return 0
