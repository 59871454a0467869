"""Where tasks run: in this process, on a local process pool, or on a Dask cluster.

A runner takes the tasks and yields their results as they finish, in any order; tasks are
independent and deterministic, so where they ran never shows in the aggregate.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import multiprocessing
import os
import signal
import threading
from collections.abc import Callable, Iterator, Sequence
from typing import TYPE_CHECKING, Any

from ..._errors import ScenarioError
from .results import TaskResult
from .spec import SweepSpec, SweepTask
from .tasks import run_task

if TYPE_CHECKING:
    from distributed import Client

__all__ = [
    "TaskRunner",
    "available_cores",
    "dask_runner",
    "process_pool_runner",
    "run_inline",
]

TaskRunner = Callable[[SweepSpec, Sequence[SweepTask]], Iterator[TaskResult]]
"""Runs tasks somewhere and yields their results as they finish, in any order."""


def run_inline(spec: SweepSpec, tasks: Sequence[SweepTask]) -> Iterator[TaskResult]:
    """Run the tasks one after another in this process."""
    for task in tasks:
        yield run_task(spec, task)


def _run_batch(spec: SweepSpec, tasks: Sequence[SweepTask]) -> list[TaskResult]:
    """Several tasks in one call: a worker's messages, and their overhead, are per batch."""
    return [run_task(spec, task) for task in tasks]


#: How often [s] a pool worker checks that the process that started it is still alive.
ORPHAN_POLL = 0.25


def _pool_worker(parent: int) -> None:
    """A pool worker's start: Ctrl-C is the parent's, and the worker dies with its parent.

    Ctrl-C is ignored (no traceback per worker). A daemon thread watches the parent: once the
    worker's parent process is no longer ``parent`` (it died, even by ``kill -9``, and the
    worker was handed to init), the worker exits at once, whatever task it is running. The
    resource tracker, whose pipe the workers held open too, then exits by itself.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()


def _watch_parent(parent: int) -> None:
    pause = threading.Event()  # never set: its wait is a sleep that reads no clock
    while os.getppid() == parent:
        pause.wait(ORPHAN_POLL)
    os._exit(70)  # no cleanup to run: the results were the parent's to keep


def available_cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not on Linux
        return os.cpu_count() or 1


def process_pool_runner(workers: int | None = None, *, batch: int | None = None) -> TaskRunner:
    """Run the tasks on a local process pool (``workers`` defaults to every core).

    Tasks go to the workers in batches of ``batch`` (default: about 1/16 of a worker's share,
    at most 16), so that the pool's overhead stays small beside the missions.
    """
    if workers is not None and workers < 1:
        raise ScenarioError("--workers", f"must be at least 1, got {workers}")

    def runner(spec: SweepSpec, tasks: Sequence[SweepTask]) -> Iterator[TaskResult]:
        count = min(workers or available_cores(), max(len(tasks), 1))
        if count == 1:
            yield from run_inline(spec, tasks)
            return
        size = batch or max(1, min(16, len(tasks) // (16 * count)))
        pool = concurrent.futures.ProcessPoolExecutor(
            max_workers=count,
            mp_context=multiprocessing.get_context("spawn"),
            initializer=_pool_worker,
            initargs=(os.getpid(),),
        )
        finished = False
        try:
            # The workers are spawned by submit(): started with Ctrl-C ignored, a terminal's
            # SIGINT to the process group cannot interrupt their imports (a traceback each).
            with _sigint_ignored():
                futures = [
                    pool.submit(_run_batch, spec, tasks[i : i + size])
                    for i in range(0, len(tasks), size)
                ]
            for future in concurrent.futures.as_completed(futures):
                yield from future.result()
            finished = True
        finally:
            if finished:
                pool.shutdown(wait=True)
            else:
                _abandon(pool)

    return runner


@contextlib.contextmanager
def _sigint_ignored() -> Iterator[None]:
    """Ctrl-C ignored in this block (in the main thread; elsewhere signals never arrive)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


#: How long [s] an abandoned pool's workers get to exit after SIGTERM before SIGKILL.
ABANDON_GRACE = 2.0


def _abandon(pool: concurrent.futures.ProcessPoolExecutor) -> None:
    """End a pool now (an interrupt or an error): tasks cancelled, workers killed mid-task.

    Waiting for the running batches could take minutes, and a second Ctrl-C arriving while
    ``shutdown(wait=True)`` joins would leave the join to the interpreter's exit, which then
    waits for the workers for good. So Ctrl-C is ignored while the pool is taken down, and
    the workers are terminated rather than awaited: their results were not kept anyway.
    """
    with _sigint_ignored():
        # A private attribute, read before shutdown() drops it: the only handle on the
        # workers that ProcessPoolExecutor has (it offers no terminate()).
        processes = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            process.terminate()
        for process in processes:
            process.join(ABANDON_GRACE)
            if process.is_alive():
                process.kill()
                process.join()
        pool.shutdown(wait=True)  # the manager thread sees the workers gone and ends


def _distributed() -> Any:
    """The ``distributed`` module (typed ``Any``: most of its API is unannotated)."""
    try:
        import distributed  # noqa: PLC0415
    except ImportError:  # pragma: no cover - depends on the installed extras
        raise ScenarioError(
            "--scheduler", "needs the 'dist' extra: pip install 'pacexec[dist]'"
        ) from None
    return distributed


def dask_runner(scheduler: str | Client, *, batch: int = 8) -> TaskRunner:
    """Run the tasks on a Dask distributed cluster: a scheduler address, or a ``Client``.

    Given an address, the runner connects for each sweep and closes its client afterwards; a
    ``Client`` it is given stays open. Tasks are sent in batches of ``batch``.
    """

    def runner(spec: SweepSpec, tasks: Sequence[SweepTask]) -> Iterator[TaskResult]:
        if not tasks:
            return
        dist = _distributed()
        owned = isinstance(scheduler, str)
        if owned:
            try:
                client = dist.Client(scheduler, timeout="10s")
            except (OSError, TimeoutError, ValueError) as exc:
                raise ScenarioError(
                    "--scheduler", f"cannot connect to {scheduler!r}: {exc}"
                ) from None
        else:
            client = scheduler
        try:
            # A key of its own (hash=False): a content-hashed key is shared by every client
            # that scatters the same spec, and one client releasing it takes the data from
            # the others' tasks ("lost dependencies").
            [shared] = client.scatter([spec], broadcast=True, hash=False)
            batches = [list(tasks[i : i + batch]) for i in range(0, len(tasks), batch)]
            futures = client.map(_run_batch, [shared] * len(batches), batches, pure=False)
            try:
                for future in dist.as_completed(futures):
                    yield from future.result()
            finally:
                client.cancel(futures)
        finally:
            if owned:
                client.close()

    return runner
