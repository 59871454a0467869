"""Running a sweep: the tasks not yet in the store, on a runner, into the aggregate."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

from .aggregation import SweepPoint, aggregate, optimal_costs
from .progress import Progress
from .results import TaskResult
from .runners import TaskRunner, process_pool_runner
from .spec import SweepSpec
from .store import ResultStore

__all__ = ["SweepRun", "run_sweep"]


@dataclass(frozen=True, slots=True)
class SweepRun:
    """What :func:`run_sweep` did: the aggregate, every task's result, and what ran now."""

    points: list[SweepPoint]
    results: list[TaskResult]
    resumed: int
    """Tasks found finished in the store and not run again."""
    ran: int


def run_sweep(
    spec: SweepSpec,
    *,
    out: Path | None = None,
    runner: TaskRunner | None = None,
    progress: TextIO | None = None,
    optimal: dict[float, float] | None = None,
) -> SweepRun:
    """Run (or resume, with ``out``) a sweep; return its aggregate and every task's result.

    ``runner`` defaults to a process pool on every core. Interrupted (KeyboardInterrupt or an
    error), the tasks finished so far are in ``out`` and a new call with the same ``out`` runs
    only the others.
    """
    runner = runner or process_pool_runner()
    store = ResultStore(out, spec) if out is not None else None
    wanted = spec.tasks()
    wanted_keys = {(t.p, t.sample) for t in wanted}
    results = [r for r in (store.load() if store is not None else []) if r.key in wanted_keys]
    finished = {r.key for r in results}
    pending = [t for t in wanted if (t.p, t.sample) not in finished]
    bar = Progress(len(wanted), len(wanted) - len(pending), progress)
    running = runner(spec, pending)
    try:
        for result in running:
            results.append(result)
            if store is not None:
                store.append(result)
            bar.advance()
    finally:
        # Interrupted between two results, a generator runner's own cleanup (its workers)
        # runs now rather than whenever the generator is collected.
        close = getattr(running, "close", None)
        if close is not None:
            close()
    if optimal is None:
        optimal = _optimal_references(spec, store)
    points = aggregate(spec, results, optimal)
    return SweepRun(points, sorted(results, key=lambda r: r.key), len(finished), len(pending))


def _optimal_references(spec: SweepSpec, store: ResultStore | None) -> dict[float, float]:
    """The optimal reference at each p: those the store keeps, the others computed (and kept).

    A reference costs 0.1-0.3 s a p on the default grid and more on finer ones: a resumed
    sweep of 19 p values would otherwise spend that again on every resume.
    """
    kept = store.load_optimal() if store is not None else {}
    missing = [p for p in spec.p_values if p not in kept]
    if missing:
        kept.update(optimal_costs(spec.scenario, missing))
        if store is not None:
            store.save_optimal(kept)
    return {p: kept[p] for p in spec.p_values}
