"""Sweeps over the initial p_passable: every strategy, N sampled worlds, common random numbers.

``python -m pacexec sweep SCENARIO --p 0.05:0.95:0.05 --samples N`` reproduces the paper's
Fig. 12 (the time saved by the parallel method over the sequential one against p) and measures
every strategy against the optimal reference (model page, section 6).

A sweep is a grid of tasks ``(p, sample)``. One task runs every strategy on the same world, on
the virtual clock, whatever clock the scenario names. The true gate width and the measurement
noise come from generators seeded by ``(seed, sample)`` alone (common random numbers):

- every mission of the task gets the same mission seed (the first word of
  ``SeedSequence(seed, spawn_key=(sample,))``) and no true width, so it samples the width from
  the prior itself (:meth:`~pacexec.Scenario.random_streams`): ``mu0(p) + sigma0 * u`` with the
  same standard normal ``u`` for every p and every strategy;
- its ``SimulatedRobot`` draws observation noise from the seed's other stream: the i-th
  observation of every strategy uses the i-th standard normal of that generator, scaled by its
  own ``s(x)``.

That makes the paired differences (the time saved by ``parallel`` over ``sequential``) far less
noisy than the means. The scenario's own ``seed``, ``true_width``, ``clock`` and p are not used.

The reference at each p is the optimal plan's expected cost with zero planning time
(:func:`~pacexec.optimal_plan`), an expectation over the prior. A strategy's ratio to it is its
mean over the sampled worlds with the gate's true passability as a control variate (its
expectation is exactly p; most of a mission time's spread is gate versus detour), divided by
the reference; its 95 % interval is several times narrower than the plain mean's.
The Gaussian prior allows a width ``<= 0`` (at p = 0.05 about 3 % of the worlds); such a gate
is simply impassable, and the worlds are kept so that the sample follows the prior that the
optimal reference integrates over (a sampled width is not validated as a given one would be).

Tasks are independent and deterministic, so they can run anywhere: in this process, on a local
process pool (the default, every core) or on a Dask distributed cluster (``--scheduler``). The
aggregate is computed from results sorted by ``(p, sample)``, so it is the same bit for bit
wherever and in whatever order they ran. With ``--out DIR`` each finished task is appended to
``DIR/results.jsonl`` as one whole line (flushed at once); a sweep started again with the same
folder skips the tasks found there (resume), and refuses a folder that holds a sweep of other
parameters (``DIR/sweep.json``: a digest of the scenario but its p, of the seed, the strategies
and pacexec's version). More samples or other p values reuse what is there. The digest cannot
see a change of pacexec's code within a version: after changing the planner, use a new folder.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import csv
import hashlib
import json
import math
import multiprocessing
import os
import signal
import sys
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

import numpy as np
from scipy import stats

from .._errors import ScenarioError
from .scenario import Scenario

if TYPE_CHECKING:
    from distributed import Client

__all__ = [
    "DEFAULT_P",
    "STRATEGY_NAMES",
    "SWEEP_DESCRIPTION",
    "MeanCI",
    "MissionRow",
    "Progress",
    "ResultStore",
    "SweepPoint",
    "SweepRun",
    "SweepSpec",
    "SweepTask",
    "TaskResult",
    "TaskRunner",
    "add_sweep_arguments",
    "aggregate",
    "available_cores",
    "dask_runner",
    "format_table",
    "optimal_costs",
    "parse_p_range",
    "plot_saving",
    "process_pool_runner",
    "run_inline",
    "run_sweep",
    "run_task",
    "sweep_command",
    "task_world",
    "write_csv",
]

#: Fewest worlds at one p for which the control variate is used (else the plain mean).
CONTROL_MIN_SAMPLES = 30

#: Bumped when the meaning of a stored task result changes; a resume with another version refuses.
RESULTS_FORMAT = 3

#: The p values of ``--p`` by default: the paper's Fig. 12 axis.
DEFAULT_P = "0.05:0.95:0.05"

#: The strategies a sweep runs by default (the built-in ones, in this order).
STRATEGY_NAMES = ("parallel", "sequential", "oracle", "naive")


def parse_p_range(text: str) -> tuple[float, ...]:
    """``"0.05:0.95:0.05"`` (start:stop:step, stop included) or ``"0.1,0.4"`` -> the p values."""
    try:
        if ":" in text:
            start, stop, step = (float(part) for part in text.split(":"))
            if not step > 0.0 or stop < start:
                raise ValueError
            count = math.floor((stop - start) / step + 1e-9) + 1
            # Rounding to 10 decimals keeps 0.05 * 3 from printing as 0.15000000000000002.
            values = tuple(round(start + i * step, 10) for i in range(count))
        else:
            values = tuple(float(part) for part in text.split(","))
    except ValueError:
        raise ScenarioError(
            "--p",
            f"expected start:stop:step (step > 0, stop >= start) or a comma-separated "
            f"list, got {text!r}",
        ) from None
    bad = [v for v in values if not 0.0 < v < 1.0]
    if bad or not values:
        raise ScenarioError("--p", f"every p must lie strictly between 0 and 1, got {text!r}")
    if len(set(values)) != len(values):
        raise ScenarioError("--p", f"p values must be distinct, got {text!r}")
    return values


# -- what a sweep runs ------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class SweepTask:
    """One cell of the sweep: the ``sample``-th world at prior ``p``."""

    p: float
    sample: int


@dataclass(frozen=True, slots=True)
class SweepSpec:
    """What a sweep runs. ``scenario`` supplies everything but p, the width and the seed."""

    scenario: Scenario
    p_values: tuple[float, ...]
    samples: int
    seed: int = 0
    strategies: tuple[str, ...] = STRATEGY_NAMES

    def __post_init__(self) -> None:
        if self.samples < 1:
            raise ScenarioError("--samples", f"must be at least 1, got {self.samples}")
        if self.seed < 0:
            raise ScenarioError("--seed", f"must be >= 0, got {self.seed}")
        unknown = [s for s in self.strategies if s not in STRATEGY_NAMES]
        if unknown or not self.strategies:
            raise ScenarioError(
                "--strategies",
                f"expected some of {', '.join(STRATEGY_NAMES)}, got {', '.join(unknown) or '-'}",
            )
        if len(set(self.strategies)) != len(self.strategies):
            raise ScenarioError("--strategies", f"named twice: {', '.join(self.strategies)}")
        if len(set(self.p_values)) != len(self.p_values) or not self.p_values:
            raise ScenarioError("--p", f"expected distinct p values, got {self.p_values}")

    def tasks(self) -> list[SweepTask]:
        """Every task, ordered by p then sample."""
        return [SweepTask(p, sample) for p in self.p_values for sample in range(self.samples)]

    def fingerprint(self) -> str:
        """A digest of everything but p and N that decides a task's result (refuses a resume)."""
        from . import __version__  # noqa: PLC0415

        document = {
            "format": RESULTS_FORMAT,
            "pacexec": __version__,
            "scenario": _neutral(self.scenario).model_dump(mode="json"),
            "seed": self.seed,
            "strategies": sorted(self.strategies),
        }
        text = json.dumps(document, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def _neutral(scenario: Scenario) -> Scenario:
    """The scenario without what a sweep does not use (p, seed, width, clock, strategy...)."""
    return scenario.with_p_passable(0.5).model_copy(
        update={
            "seed": 0,
            "true_width": None,
            "clock": "virtual",
            "strategy": "parallel",
            "description": "",
        }
    )


@dataclass(frozen=True, slots=True)
class MissionRow:
    """One strategy's mission on one world: the figures a sweep keeps."""

    strategy: str
    mission_time: float
    planning_time: float
    idle_time: float
    route: str | None
    cycles: int
    episodes: int
    observations: int
    outcome: str


@dataclass(frozen=True, slots=True)
class TaskResult:
    """Every strategy's mission on the task's world (the unit the store keeps, one line)."""

    p: float
    sample: int
    true_width: float
    mission_seed: int
    missions: tuple[MissionRow, ...]

    @property
    def key(self) -> tuple[float, int]:
        return (self.p, self.sample)

    def mission(self, strategy: str) -> MissionRow:
        for row in self.missions:
            if row.strategy == strategy:
                return row
        raise KeyError(strategy)

    def to_json(self) -> str:
        document = {
            "p": self.p,
            "sample": self.sample,
            "true_width": self.true_width,
            "mission_seed": self.mission_seed,
            "missions": [
                {field: getattr(row, field) for field in MissionRow.__slots__}
                for row in self.missions
            ],
        }
        return json.dumps(document, sort_keys=True)

    @classmethod
    def from_json(cls, line: str) -> TaskResult:
        document = json.loads(line)
        return cls(
            p=float(document["p"]),
            sample=int(document["sample"]),
            true_width=float(document["true_width"]),
            mission_seed=int(document["mission_seed"]),
            missions=tuple(MissionRow(**row) for row in document["missions"]),
        )


def task_world(spec: SweepSpec, task: SweepTask) -> tuple[Scenario, float, int]:
    """The scenario of the task's missions, the true width they meet and their seed.

    The mission seed is the first word of ``SeedSequence(seed, spawn_key=(sample,))``; the
    scenario is ``spec.scenario`` at the task's p with that seed and no true width, so each
    mission samples the width itself (:meth:`~pacexec.Scenario.random_streams`): the first
    standard normal ``u`` of the seed's first stream gives ``mu0(p) + sigma0 * u``, and the
    second stream gives the observation noise.
    """
    sequence = np.random.SeedSequence(spec.seed, spawn_key=(task.sample,))
    mission_seed = int(sequence.generate_state(1)[0])
    scenario = spec.scenario.with_p_passable(task.p).model_copy(update={"true_width": None})
    scenario = scenario.with_overrides(seed=mission_seed)
    width, _sampled, _noise = scenario.random_streams()
    return scenario, width, mission_seed


def run_task(spec: SweepSpec, task: SweepTask) -> TaskResult:
    """Run every strategy of ``spec`` on the task's world, on the virtual clock."""
    from .._executive.executive import run_mission_sync  # noqa: PLC0415  (workers import lazily)

    scenario, true_width, mission_seed = task_world(spec, task)
    missions = []
    for strategy in spec.strategies:
        result = run_mission_sync(scenario, strategy=strategy, clock="virtual")
        if result.true_width != true_width:  # pragma: no cover - a change in Mission's sampling
            raise RuntimeError(
                f"the mission met width {result.true_width}, the sweep expected {true_width}"
            )
        missions.append(
            MissionRow(
                strategy=strategy,
                mission_time=result.mission_time,
                planning_time=result.planning_time,
                idle_time=result.idle_time,
                route=result.route,
                cycles=result.cycles,
                episodes=result.episodes,
                observations=len(result.observations),
                outcome=result.outcome,
            )
        )
    return TaskResult(task.p, task.sample, true_width, mission_seed, tuple(missions))


# -- where tasks run --------------------------------------------------------------------------

TaskRunner = Callable[[SweepSpec, Sequence[SweepTask]], Iterator[TaskResult]]
"""Runs tasks somewhere and yields their results as they finish, in any order."""


def run_inline(spec: SweepSpec, tasks: Sequence[SweepTask]) -> Iterator[TaskResult]:
    """Run the tasks one after another in this process."""
    for task in tasks:
        yield run_task(spec, task)


def _run_batch(spec: SweepSpec, tasks: Sequence[SweepTask]) -> list[TaskResult]:
    return [run_task(spec, task) for task in tasks]


def _quiet_worker() -> None:
    """Ctrl-C is the parent's to handle: a worker ignores it (no traceback per worker)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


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
            initializer=_quiet_worker,
        )
        try:
            futures = [
                pool.submit(_run_batch, spec, tasks[i : i + size])
                for i in range(0, len(tasks), size)
            ]
            for future in concurrent.futures.as_completed(futures):
                yield from future.result()
        finally:
            pool.shutdown(wait=True, cancel_futures=True)

    return runner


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
            [shared] = client.scatter([spec], broadcast=True)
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


# -- aggregation ------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class MeanCI:
    """A sample mean with the half-width of its 95% confidence interval (Student's t)."""

    mean: float
    half_width: float
    n: int

    @classmethod
    def of(cls, values: Iterable[float]) -> MeanCI:
        data = np.fromiter(values, dtype=np.float64)
        n = data.size
        if n == 0:
            return cls(math.nan, math.nan, 0)
        mean = float(data.mean())
        if n == 1:
            return cls(mean, math.inf, 1)
        sem = float(data.std(ddof=1)) / math.sqrt(n)
        return cls(mean, float(stats.t.ppf(0.975, n - 1)) * sem, n)

    @classmethod
    def controlled(
        cls,
        values: Iterable[float],
        control: Iterable[float],
        control_mean: float,
        *,
        min_samples: int = CONTROL_MIN_SAMPLES,
    ) -> MeanCI:
        """The mean of ``values`` with a control variate whose expectation is ``control_mean``.

        ``values - b (control - control_mean)`` with the least-squares ``b``: the same
        expectation, a far narrower interval when ``control`` explains much of the spread
        (the residual's Student-t interval, n - 2 degrees of freedom). Below ``min_samples``
        values the plain mean is returned: ``b`` estimated from a handful of worlds can move
        the mean far off while the interval, which ignores the error of ``b``, stays narrow.
        """
        y = np.fromiter(values, dtype=np.float64)
        c = np.fromiter(control, dtype=np.float64)
        n = y.size
        spread = float(np.var(c)) if n else 0.0
        if n < max(min_samples, 3) or spread == 0.0:
            return cls.of(y)
        b = float(np.mean((c - c.mean()) * (y - y.mean()))) / spread
        adjusted = y - b * (c - control_mean)
        sem = float(np.std(y - b * c, ddof=2)) / math.sqrt(n)
        return cls(float(adjusted.mean()), float(stats.t.ppf(0.975, n - 2)) * sem, n)

    def scaled(self, factor: float) -> MeanCI:
        return MeanCI(self.mean * factor, self.half_width * factor, self.n)


@dataclass(frozen=True, slots=True)
class SweepPoint:
    """The aggregate at one p: mean mission times, the paired saving, the optimal reference."""

    p: float
    mission_time: dict[str, MeanCI]
    """Plain sample means per strategy."""
    controlled: dict[str, MeanCI]
    """The same expectations with the gate's true passability as a control variate (its
    expectation is exactly p): most of a mission time's spread is detour versus gate, so these
    intervals are several times narrower. Ratios to the optimal reference use these."""
    saved: MeanCI | None
    """sequential - parallel, paired by world (None unless both strategies ran)."""
    optimal_cost: float
    """The optimal plan's expected cost with zero planning time (:func:`~pacexec.optimal_plan`)."""
    faults: int
    """Missions at this p that did not end normally (their times are still counted)."""

    @property
    def n(self) -> int:
        return next(iter(self.mission_time.values())).n

    def ratio_to_optimal(self, strategy: str) -> MeanCI:
        """Mean mission time (controlled) over the optimal reference, with its 95% interval."""
        return self.controlled[strategy].scaled(1.0 / self.optimal_cost)


def optimal_costs(scenario: Scenario, p_values: Iterable[float]) -> dict[float, float]:
    """The optimal reference at each p (about 0.1-0.3 s each)."""
    from .._planning.optimal import optimal_plan  # noqa: PLC0415

    return {
        p: optimal_plan(scenario.with_p_passable(p).world, estimate_error=False).optimal_cost
        for p in p_values
    }


def aggregate(
    spec: SweepSpec,
    results: Iterable[TaskResult],
    optimal: dict[float, float] | None = None,
) -> list[SweepPoint]:
    """Per-p aggregates from task results in any order (sorted first: bit-identical sums).

    Results of tasks outside ``spec`` are ignored; ``optimal`` (default: computed) maps p to the
    optimal reference.
    """
    wanted = {(t.p, t.sample) for t in spec.tasks()}
    by_key = {r.key: r for r in results if r.key in wanted}
    ordered = [by_key[k] for k in sorted(by_key)]
    reference = optimal_costs(spec.scenario, spec.p_values) if optimal is None else optimal
    points = []
    for p in spec.p_values:
        at_p = [r for r in ordered if r.p == p]
        times = {s: MeanCI.of(r.mission(s).mission_time for r in at_p) for s in spec.strategies}
        width = spec.scenario.world.robot_width
        passable = [float(r.true_width > width) for r in at_p]
        controlled = {
            s: MeanCI.controlled((r.mission(s).mission_time for r in at_p), passable, p)
            for s in spec.strategies
        }
        saved = None
        if {"parallel", "sequential"} <= set(spec.strategies):
            saved = MeanCI.of(
                r.mission("sequential").mission_time - r.mission("parallel").mission_time
                for r in at_p
            )
        faults = sum(m.outcome != "normal" for r in at_p for m in r.missions)
        points.append(SweepPoint(p, times, controlled, saved, reference[p], faults))
    return points


# -- the store that makes a sweep resumable ---------------------------------------------------


class ResultStore:
    """``results.jsonl`` (one task a line) and ``sweep.json`` (the fingerprint) in a folder."""

    def __init__(self, folder: Path, spec: SweepSpec) -> None:
        self.folder = folder
        self.path = folder / "results.jsonl"
        header = folder / "sweep.json"
        fingerprint = spec.fingerprint()
        if folder.exists() and not folder.is_dir():
            raise ScenarioError("--out", f"{folder} is not a folder")
        if header.exists():
            try:
                stored = json.loads(header.read_text()).get("fingerprint")
            except (json.JSONDecodeError, AttributeError):
                stored = None
            if stored != fingerprint:
                raise ScenarioError(
                    "--out",
                    f"{folder} holds a sweep of other parameters (fingerprint {stored}, this "
                    f"sweep {fingerprint}); choose another folder or delete it",
                )
        else:
            try:
                folder.mkdir(parents=True, exist_ok=True)
                header.write_text(json.dumps({"fingerprint": fingerprint}) + "\n")
            except OSError as exc:
                raise ScenarioError("--out", f"cannot write {folder}: {exc.strerror}") from None

    def load(self) -> list[TaskResult]:
        """The finished tasks (a last line cut short by an interrupted run is not one)."""
        if not self.path.exists():
            return []
        results: dict[tuple[float, int], TaskResult] = {}
        with self.path.open(encoding="utf-8") as handle:
            for line in handle:
                if line.endswith("\n"):
                    result = TaskResult.from_json(line)
                    results.setdefault(result.key, result)
        return list(results.values())

    def append(self, result: TaskResult) -> None:
        """Add one finished task: one whole line, flushed at once."""
        with self.path.open("a", encoding="utf-8") as handle:
            handle.write(result.to_json() + "\n")
            handle.flush()


class Progress:
    """A one-line progress bar on a terminal (stderr by default); silent elsewhere."""

    def __init__(self, total: int, done: int, stream: TextIO | None = None) -> None:
        self.total, self.done = total, done
        self.stream = sys.stderr if stream is None else stream
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = bool(isatty()) if callable(isatty) else False
        self._drawn = -1
        self._draw()

    def advance(self) -> None:
        self.done += 1
        self._draw()

    def _draw(self) -> None:
        if not self.enabled or self.total == 0:
            return
        percent = 100 * self.done // self.total
        if percent == self._drawn and self.done != self.total:
            return  # redraw once per percent: a long sweep writes a few hundred bytes
        self._drawn = percent
        width = 30
        filled = width * self.done // self.total
        bar = "#" * filled + "-" * (width - filled)
        self.stream.write(f"\rsweep [{bar}] {self.done}/{self.total} tasks {percent:3d}%")
        if self.done == self.total:
            self.stream.write("\n")
        self.stream.flush()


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
    for result in runner(spec, pending):
        results.append(result)
        if store is not None:
            store.append(result)
        bar.advance()
    points = aggregate(spec, results, optimal)
    return SweepRun(points, sorted(results, key=lambda r: r.key), len(finished), len(pending))


# -- output -----------------------------------------------------------------------------------


def write_csv(points: Sequence[SweepPoint], strategies: Sequence[str], path: Path) -> None:
    """One row per p: per strategy the plain mean and its 95% CI half-width, the controlled
    mean (:attr:`SweepPoint.controlled`) and its half-width, and the ratio to the optimal
    reference with its half-width; then the paired saving (sequential - parallel) and faults."""
    header = ["p", "samples", "optimal_cost"]
    for s in strategies:
        header += [f"{s}_mean", f"{s}_ci95", f"{s}_cv_mean", f"{s}_cv_ci95"]
        header += [f"{s}_ratio", f"{s}_ratio_ci95"]
    header += ["saved_mean", "saved_ci95", "faults"]
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(header)
        for pt in points:
            row: list[object] = [f"{pt.p:g}", pt.n, f"{pt.optimal_cost:.6f}"]
            for s in strategies:
                m, c, r = pt.mission_time[s], pt.controlled[s], pt.ratio_to_optimal(s)
                row += [f"{m.mean:.6f}", f"{m.half_width:.6f}", f"{c.mean:.6f}"]
                row += [f"{c.half_width:.6f}", f"{r.mean:.6f}", f"{r.half_width:.6f}"]
            saved = pt.saved
            row += [f"{saved.mean:.6f}", f"{saved.half_width:.6f}"] if saved else ["", ""]
            row.append(pt.faults)
            writer.writerow(row)


def format_table(points: Sequence[SweepPoint], strategies: Sequence[str]) -> str:
    """Two blocks: mean mission times (95% CI) with the paired saving; ratios to optimal."""
    has_saved = all(pt.saved is not None for pt in points)
    head = f"{'p':>5} {'optimal':>8}" + "".join(f" {s:>15}" for s in strategies)
    lines = [
        "mean mission time [s] ± 95% CI",
        head + (f" {'saved seq-par':>15}" if has_saved else ""),
    ]
    for pt in points:
        line = f"{pt.p:>5g} {pt.optimal_cost:>8.2f}"
        for s in strategies:
            m = pt.mission_time[s]
            line += f" {m.mean:>8.2f} ±{m.half_width:>5.2f}"
        if pt.saved is not None:
            line += f" {pt.saved.mean:>8.2f} ±{pt.saved.half_width:>5.2f}"
        if pt.faults:
            line += f"  [{pt.faults} faults]"
        lines.append(line)
    lines += [
        "",
        "mean mission time / optimal reference ± 95% CI (passability as control variate from "
        f"{CONTROL_MIN_SAMPLES} worlds a p on)",
        f"{'p':>5}" + "".join(f" {s:>15}" for s in strategies),
    ]
    for pt in points:
        ratios = (pt.ratio_to_optimal(s) for s in strategies)
        lines.append(
            f"{pt.p:>5g}" + "".join(f" {r.mean:>8.4f} ±{r.half_width:>5.3f}" for r in ratios)
        )
    return "\n".join(lines)


def plot_saving(points: Sequence[SweepPoint], path: Path, *, title: str | None = None) -> Path:
    """Fig. 12: the time saved by parallel over sequential against p, with the reference gap.

    Left: the paired saving (95% CI) and ``sequential - optimal`` (the controlled mean), about
    the most a scheduler could save over the sequential method. Right: each strategy's mean
    mission time over the optimal reference (:meth:`SweepPoint.ratio_to_optimal`). Drawn on a
    :class:`matplotlib.figure.Figure` (pyplot's state is left alone).
    """
    from .plot import _require_matplotlib  # noqa: PLC0415

    matplotlib = _require_matplotlib()
    fig = matplotlib.figure.Figure(figsize=(10, 4), layout="constrained")
    ax_saved, ax_ratio = fig.subplots(1, 2)
    p = [pt.p for pt in points]
    strategies = list(points[0].mission_time)
    if all(pt.saved is not None for pt in points):
        saved = [pt.saved for pt in points if pt.saved is not None]
        ax_saved.errorbar(
            p,
            [s.mean for s in saved],
            yerr=[s.half_width for s in saved],
            marker="o",
            ms=4,
            capsize=3,
            label="saved: sequential − parallel (95% CI)",
        )
        gap = [pt.controlled["sequential"].mean - pt.optimal_cost for pt in points]
        ax_saved.plot(p, gap, "k--", lw=1, label="sequential − optimal (the most to save)")
        ax_saved.axhline(0.0, color="0.5", lw=0.6)
    ax_saved.set(xlabel="initial p_passable", ylabel="time [s]", title="Time saved (Fig. 12)")
    ax_saved.grid(alpha=0.3)
    ax_saved.legend(fontsize=8)
    styles = ("o-", "s--", "^-", "x:", "d-.")
    for i, strategy in enumerate(strategies):
        ratios = [pt.ratio_to_optimal(strategy) for pt in points]
        ax_ratio.errorbar(
            p,
            [r.mean for r in ratios],
            yerr=[r.half_width for r in ratios],
            fmt=styles[i % len(styles)],
            ms=3.5,
            lw=1.1,
            capsize=2,
            mfc="none",
            label=strategy,
        )
    ax_ratio.axhline(1.0, color="k", lw=0.8)
    ax_ratio.set(
        xlabel="initial p_passable",
        ylabel="mean mission time / optimal",
        title="Distance from the limit (1 = optimal plan)",
    )
    ax_ratio.grid(alpha=0.3)
    ax_ratio.legend(fontsize=8)
    if title:
        fig.suptitle(title, fontsize=10)
    out = Path(path)
    fig.savefig(out, dpi=110)
    return out


# -- the command line -------------------------------------------------------------------------

SWEEP_DESCRIPTION = """\
Run every strategy on N sampled worlds at each initial p_passable (common random numbers: the
same true widths and measurement noise for every strategy) and print, per p, the mean mission
time of each strategy with its 95% confidence interval, the time saved by parallel over
sequential (paired) and each strategy's ratio to the optimal reference. Missions run on the
virtual clock; tasks run on a local process pool (every core) or on a Dask cluster. With --out
the finished tasks are kept on disk and the same command resumes an interrupted sweep.
"""


def add_sweep_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``pacexec sweep``."""
    parser.add_argument("scenario", metavar="SCENARIO", help="scenario file (YAML)")
    parser.add_argument(
        "--p",
        default=DEFAULT_P,
        metavar="RANGE",
        help=f"start:stop:step (stop included) or a comma-separated list (default {DEFAULT_P})",
    )
    parser.add_argument(
        "--samples", type=int, required=True, metavar="N", help="worlds sampled at each p"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the sampled worlds")
    parser.add_argument(
        "--out", metavar="DIR", help="keep finished tasks in DIR; the same command resumes"
    )
    parser.add_argument(
        "--workers", type=int, metavar="N", help="local processes (default: every core)"
    )
    parser.add_argument(
        "--scheduler", metavar="ADDRESS", help="run on a Dask distributed scheduler instead"
    )
    parser.add_argument("--csv", metavar="FILE", help="write the per-p table as CSV")
    parser.add_argument(
        "--plot", metavar="FILE", help="draw Fig. 12 as a PNG (needs pacexec[plot])"
    )
    parser.add_argument(
        "--strategies",
        nargs="+",
        choices=STRATEGY_NAMES,
        default=list(STRATEGY_NAMES),
        metavar="NAME",
        help=f"strategies to run (default: {' '.join(STRATEGY_NAMES)})",
    )


def _writable(option: str, value: str | None) -> Path | None:
    if value is None:
        return None
    path = Path(value)
    if not path.parent.is_dir():
        raise ScenarioError(option, f"no such folder: {path.parent}")
    if path.is_dir():
        raise ScenarioError(option, f"{path} is a folder, expected a file")
    return path


def sweep_command(args: argparse.Namespace, out: TextIO) -> int:
    """Run ``pacexec sweep`` from parsed arguments; mistakes raise ScenarioError (exit 2)."""
    from .scenario import load_scenario  # noqa: PLC0415

    # Everything a user can get wrong is checked before the first task runs.
    scenario = load_scenario(args.scenario)
    spec = SweepSpec(
        scenario=scenario,
        p_values=parse_p_range(args.p),
        samples=args.samples,
        seed=args.seed,
        strategies=tuple(args.strategies),
    )
    if args.workers is not None and args.scheduler is not None:
        raise ScenarioError("--workers", "applies to the local pool; not with --scheduler")
    runner = (
        dask_runner(args.scheduler)
        if args.scheduler is not None
        else process_pool_runner(args.workers)
    )
    csv_path = _writable("--csv", args.csv)
    plot_path = _writable("--plot", args.plot)
    if plot_path is not None:
        from .plot import _require_matplotlib  # noqa: PLC0415

        try:
            _require_matplotlib()
        except ImportError as exc:
            raise ScenarioError("--plot", str(exc)) from None
    folder = Path(args.out) if args.out is not None else None
    if folder is not None:
        ResultStore(folder, spec)  # refuses a folder of another sweep now, not after the run
    try:
        done = run_sweep(spec, out=folder, runner=runner)
    except KeyboardInterrupt:
        hint = " (finished tasks are kept: run the same command to resume)" if folder else ""
        print(f"pacexec sweep: interrupted{hint}", file=sys.stderr)
        raise
    strategies = list(spec.strategies)
    # The files first: a reader that closes the pipe early (`| head`) must not cost them.
    if csv_path is not None:
        write_csv(done.points, strategies, csv_path)
    if plot_path is not None:
        plot_saving(
            done.points,
            plot_path,
            title=f"{Path(args.scenario).name}: N = {spec.samples} worlds per p, seed {spec.seed}",
        )
    print(
        f"{args.scenario}: {len(spec.p_values)} p values x {spec.samples} worlds, seed "
        f"{spec.seed}, {len(spec.tasks())} tasks ({done.ran} run, {done.resumed} resumed)",
        file=out,
    )
    print(format_table(done.points, strategies), file=out)
    return 1 if any(pt.faults for pt in done.points) else 0
