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

``python -m pacexec learn --out FILE [--quick] [--workers N]`` calls :func:`learn_main`.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from ..._model.world import World
from ..plans.forest import PlanForest
from ..predictor import N_P_BINS, DataSet, p_bin
from .grid import DEFAULT_GRID, QUICK_GRID, LearnGrid

__all__ = [
    "DEFAULT_GRID",
    "QUICK_GRID",
    "LearnGrid",
    "collect",
    "learn",
    "learn_main",
    "solve_scenario",
    "thin",
]


def solve_scenario(world: World, origin: float, grid: LearnGrid, index: int) -> DataSet:
    """Refine every candidate of one scenario to exhaustion; a seeded sample of its nodes."""
    forest = PlanForest(world, origin, world.prior, settings=grid.settings, archive=False)
    parts: list[DataSet] = []
    for _ in range(grid.max_steps):
        if forest.open_counts().sum() == 0:
            break
        rec = forest.expand()
        parts.append(DataSet(rec.dc_ub, rec.sigma2, rec.p, rec.improvement))
    nodes = DataSet.concat(parts, {})
    if len(nodes) > grid.nodes_per_scenario:
        rng = np.random.default_rng([grid.seed, index])
        keep = np.sort(rng.choice(len(nodes), grid.nodes_per_scenario, replace=False))
        nodes = nodes.subset(keep)
    return nodes


def _solve(args: tuple[dict[str, Any], float, LearnGrid, int]) -> DataSet:
    fields, origin, grid, index = args
    return solve_scenario(World.model_validate(fields), origin, grid, index)


def collect(
    grid: LearnGrid,
    *,
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> list[DataSet]:
    """The sampled nodes of every scenario of ``grid``, in scenario order.

    ``workers`` processes (default: every core; 1 solves in this process); ``progress`` is
    called with (done, total) after each scenario.
    """
    jobs = [
        (world.model_dump(), origin, grid, i) for i, (world, origin) in enumerate(grid.worlds())
    ]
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


def thin(nodes: DataSet, grid: LearnGrid) -> DataSet:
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
    grid: LearnGrid = DEFAULT_GRID,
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


def learn_main(out: Path, *, quick: bool = False, workers: int | None = None) -> int:
    """``python -m pacexec learn --out FILE [--quick] [--workers N]``: build and save a data set.

    Solves :data:`DEFAULT_GRID` (or :data:`QUICK_GRID` with ``quick``) on ``workers`` processes
    (default every core), showing progress on stderr, and writes the data set to ``out``.
    Returns the exit status (0, or 1 when the file cannot be written).
    """
    grid = QUICK_GRID if quick else DEFAULT_GRID
    n = len(grid.worlds())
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
