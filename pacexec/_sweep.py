"""Sweeps over the initial p_passable: every strategy, N sampled worlds, common random numbers.

A sweep is a grid of tasks ``(p, sample)``. One task runs every strategy on the same world: the
true gate width and the measurement noise come from generators seeded by ``(seed, sample)``
alone, so every strategy and every p meets the same standard-normal draws (common random
numbers): the width is ``mu0(p) + sigma0 * u`` with the same ``u`` for every p, and the i-th
observation of every strategy uses the same noise draw scaled by its own ``s(x)``. That makes
the paired differences (time saved by ``parallel`` over ``sequential``) far less noisy than the
means.

Tasks are independent and deterministic, so they can run anywhere: in this process, on a local
process pool (the default, every core) or on a Dask distributed cluster; the aggregate is
computed from results sorted by task, so it is the same bit for bit wherever they ran. Finished
tasks are appended to ``results.jsonl`` in the output folder as they complete; a sweep started
again with the same folder and parameters skips them (resume).
"""

from __future__ import annotations

import concurrent.futures
import csv
import hashlib
import json
import math
import os
import sys
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

import numpy as np
from scipy import stats

from ._errors import ScenarioError
from ._scenario import Scenario

__all__ = [
    "SweepPoint",
    "SweepSpec",
    "SweepTask",
    "parse_p_range",
    "run_sweep",
    "run_task",
]

#: Bumped when the meaning of a stored task result changes; a resume with another version refuses.
RESULTS_FORMAT = 1


def parse_p_range(text: str) -> tuple[float, ...]:
    """``"0.05:0.95:0.05"`` (start:stop:step, stop included) or ``"0.1,0.4"`` -> the p values."""
    try:
        if ":" in text:
            start, stop, step = (float(part) for part in text.split(":"))
            if step <= 0.0 or stop < start:
                raise ValueError
            count = round((stop - start) / step) + 1
            # Rounding to 10 decimals keeps 0.05 * 3 from printing as 0.15000000000000002.
            values = tuple(round(start + i * step, 10) for i in range(count))
        else:
            values = tuple(float(part) for part in text.split(","))
    except ValueError:
        raise ScenarioError(
            "--p", f"expected start:stop:step or a comma-separated list, got {text!r}"
        ) from None
    bad = [v for v in values if not 0.0 < v < 1.0]
    if bad or not values:
        raise ScenarioError("--p", f"every p must lie strictly between 0 and 1, got {bad or text}")
    return values


@dataclass(frozen=True, slots=True)
class SweepTask:
    """One cell of the sweep: the ``sample``-th world at the ``p_index``-th p."""

    p_index: int
    p: float
    sample: int


@dataclass(frozen=True, slots=True)
class SweepSpec:
    """What a sweep runs. ``scenario`` supplies everything but p, the width and the seed."""

    scenario: Scenario
    p_values: tuple[float, ...]
    samples: int
    seed: int
    strategies: tuple[str, ...]

    def tasks(self) -> list[SweepTask]:
        return [
            SweepTask(i, p, sample)
            for i, p in enumerate(self.p_values)
            for sample in range(self.samples)
        ]

    def fingerprint(self) -> str:
        """A digest of everything that decides a task's result (used to refuse a wrong resume)."""
        document = {
            "format": RESULTS_FORMAT,
            "scenario": self.scenario.model_dump(mode="json"),
            "seed": self.seed,
            "strategies": list(self.strategies),
        }
        text = json.dumps(document, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def task_world(spec: SweepSpec, task: SweepTask) -> tuple[Scenario, float, int]:
    """The scenario at the task's p, its true width and the mission seed (common random numbers)."""
    children = np.random.SeedSequence(spec.seed, spawn_key=(task.sample,)).spawn(2)
    u = float(np.random.default_rng(children[0]).standard_normal())
    mission_seed = int(children[1].generate_state(1)[0])
    scenario = spec.scenario.with_p_passable(task.p)
    world = scenario.world
    true_width = world.prior_mean + world.sigma0 * u
    return scenario, true_width, mission_seed


def run_task(spec: SweepSpec, task: SweepTask) -> list[dict[str, Any]]:
    """Run every strategy of ``spec`` on the task's world; one summary row per strategy."""
    from ._executive import run_mission_sync  # noqa: PLC0415  (workers import lazily)

    scenario, true_width, mission_seed = task_world(spec, task)
    rows: list[dict[str, Any]] = []
    for strategy in spec.strategies:
        result = run_mission_sync(
            scenario, strategy=strategy, seed=mission_seed, true_width=true_width
        )
        rows.append(
            {
                "p_index": task.p_index,
                "p": task.p,
                "sample": task.sample,
                "strategy": strategy,
                "true_width": true_width,
                "mission_time": result.mission_time,
                "planning_time": result.planning_time,
                "idle_time": result.idle_time,
                "route": result.route,
                "cycles": result.cycles,
            }
        )
    return rows


# -- where tasks run --------------------------------------------------------------------------

TaskRunner = Callable[[SweepSpec, Sequence[SweepTask]], Iterator[list[dict[str, Any]]]]


def run_inline(spec: SweepSpec, tasks: Sequence[SweepTask]) -> Iterator[list[dict[str, Any]]]:
    """Run the tasks one after another in this process."""
    for task in tasks:
        yield run_task(spec, task)


def process_pool_runner(workers: int | None) -> TaskRunner:
    """Run the tasks on a local process pool (``workers`` defaults to every core)."""

    def runner(spec: SweepSpec, tasks: Sequence[SweepTask]) -> Iterator[list[dict[str, Any]]]:
        count = workers or os.cpu_count() or 1
        if count == 1 or len(tasks) <= 1:
            yield from run_inline(spec, tasks)
            return
        with concurrent.futures.ProcessPoolExecutor(max_workers=count) as pool:
            futures = [pool.submit(run_task, spec, task) for task in tasks]
            try:
                for future in concurrent.futures.as_completed(futures):
                    yield future.result()
            finally:
                for future in futures:
                    future.cancel()

    return runner


def dask_runner(address: str | Any) -> TaskRunner:
    """Run the tasks on a Dask distributed cluster (a scheduler address, or a ``Client``)."""

    def runner(spec: SweepSpec, tasks: Sequence[SweepTask]) -> Iterator[list[dict[str, Any]]]:
        try:
            from distributed import Client, as_completed  # noqa: PLC0415
        except ImportError:  # pragma: no cover - depends on the installed extras
            raise ScenarioError(
                "--scheduler", "needs the 'dist' extra: pip install 'pacexec[dist]'"
            ) from None
        owned = not isinstance(address, Client)
        client = Client(address) if owned else address
        try:
            futures = client.map(run_task, [spec] * len(tasks), tasks, pure=False)
            for future in as_completed(futures):
                yield future.result()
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


@dataclass(frozen=True, slots=True)
class SweepPoint:
    """The aggregate at one p: per-strategy mean mission times, the saving, the reference."""

    p: float
    mission_time: dict[str, MeanCI]
    saved_parallel_vs_sequential: MeanCI | None
    optimal_cost: float

    def ratio_to_optimal(self, strategy: str) -> float:
        return self.mission_time[strategy].mean / self.optimal_cost


def aggregate(spec: SweepSpec, rows: Sequence[dict[str, Any]]) -> list[SweepPoint]:
    """Per-p aggregates, from rows in any order (they are sorted first, for bit-identical sums)."""
    from ._optimal import optimal_plan  # noqa: PLC0415

    ordered = sorted(rows, key=lambda r: (r["p_index"], r["sample"], r["strategy"]))
    points = []
    for index, p in enumerate(spec.p_values):
        at_p = [r for r in ordered if r["p_index"] == index]
        times = {
            s: MeanCI.of(r["mission_time"] for r in at_p if r["strategy"] == s)
            for s in spec.strategies
        }
        saved = None
        if {"parallel", "sequential"} <= set(spec.strategies):
            by_sample: dict[int, dict[str, float]] = {}
            for r in at_p:
                by_sample.setdefault(r["sample"], {})[r["strategy"]] = r["mission_time"]
            saved = MeanCI.of(v["sequential"] - v["parallel"] for v in by_sample.values())
        optimal = optimal_plan(spec.scenario.with_p_passable(p).world).optimal_cost
        points.append(SweepPoint(p, times, saved, optimal))
    return points


# -- the store that makes a sweep resumable ---------------------------------------------------


class ResultStore:
    """``results.jsonl`` + ``sweep.json`` in a folder; whole lines only, flushed per task."""

    def __init__(self, folder: Path, spec: SweepSpec) -> None:
        self.folder = folder
        self.path = folder / "results.jsonl"
        folder.mkdir(parents=True, exist_ok=True)
        header = folder / "sweep.json"
        fingerprint = spec.fingerprint()
        if header.exists():
            stored = json.loads(header.read_text()).get("fingerprint")
            if stored != fingerprint:
                raise ScenarioError(
                    "--out",
                    f"{folder} holds a sweep of other parameters (fingerprint {stored}, this "
                    f"sweep {fingerprint}); choose another folder or delete it",
                )
        else:
            header.write_text(json.dumps({"fingerprint": fingerprint}) + "\n")

    def load(self) -> list[dict[str, Any]]:
        if not self.path.exists():
            return []
        rows = []
        with self.path.open() as handle:
            for line in handle:
                # A line cut short by an interrupted run is not a finished task: skip it.
                if line.endswith("\n"):
                    rows.append(json.loads(line))
        return rows

    def append(self, rows: Sequence[dict[str, Any]]) -> None:
        with self.path.open("a") as handle:
            handle.write("".join(json.dumps(r, sort_keys=True) + "\n" for r in rows))
            handle.flush()


class Progress:
    """A one-line progress bar on a terminal; silent elsewhere."""

    def __init__(self, total: int, done: int, stream: TextIO | None = None) -> None:
        self.total, self.done = total, done
        self.stream = sys.stderr if stream is None else stream
        self.enabled = self.stream.isatty()

    def advance(self) -> None:
        self.done += 1
        if self.enabled:
            width = 30
            filled = round(width * self.done / max(self.total, 1))
            bar = "#" * filled + "-" * (width - filled)
            self.stream.write(f"\rsweep [{bar}] {self.done}/{self.total} tasks")
            if self.done == self.total:
                self.stream.write("\n")
            self.stream.flush()


def run_sweep(
    spec: SweepSpec,
    *,
    out: Path | None = None,
    runner: TaskRunner | None = None,
    progress: TextIO | None = None,
) -> tuple[list[SweepPoint], list[dict[str, Any]]]:
    """Run (or resume) a sweep; return its per-p aggregate and every task's rows."""
    runner = runner or process_pool_runner(None)
    store = ResultStore(out, spec) if out is not None else None
    rows = store.load() if store is not None else []
    finished = {(r["p_index"], r["sample"]) for r in rows}
    pending = [t for t in spec.tasks() if (t.p_index, t.sample) not in finished]
    bar = Progress(len(spec.tasks()), len(spec.tasks()) - len(pending), progress)
    for task_rows in runner(spec, pending):
        rows.extend(task_rows)
        if store is not None:
            store.append(task_rows)
        bar.advance()
    return aggregate(spec, rows), rows


def write_csv(points: Sequence[SweepPoint], strategies: Sequence[str], path: Path) -> None:
    """One row per p: mean and CI half-width per strategy, the saving, the reference, ratios."""
    header = ["p", "optimal_cost"]
    for s in strategies:
        header += [f"{s}_mean", f"{s}_ci95", f"{s}_ratio_to_optimal"]
    header += ["saved_mean", "saved_ci95", "samples"]
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        for pt in points:
            row: list[object] = [pt.p, f"{pt.optimal_cost:.6f}"]
            for s in strategies:
                m = pt.mission_time[s]
                row += [f"{m.mean:.6f}", f"{m.half_width:.6f}", f"{pt.ratio_to_optimal(s):.6f}"]
            saved = pt.saved_parallel_vs_sequential
            row += (
                [f"{saved.mean:.6f}", f"{saved.half_width:.6f}"] if saved else ["", ""]
            )
            row.append(next(iter(pt.mission_time.values())).n)
            writer.writerow(row)


def plot_saving(points: Sequence[SweepPoint], path: Path) -> None:
    """Fig. 12: time saved by parallel over sequential against p, with the reference gap."""
    from ._plot import require_pyplot  # noqa: PLC0415

    plt = require_pyplot()
    p = [pt.p for pt in points]
    fig, (ax_saved, ax_ratio) = plt.subplots(1, 2, figsize=(11, 4.2))
    saved = [pt.saved_parallel_vs_sequential for pt in points]
    if all(s is not None for s in saved):
        means = [s.mean for s in saved if s is not None]
        errs = [s.half_width for s in saved if s is not None]
        ax_saved.errorbar(p, means, yerr=errs, marker="o", capsize=3, label="parallel vs sequential")
        gap = [pt.mission_time["sequential"].mean - pt.optimal_cost for pt in points]
        ax_saved.plot(p, gap, "k--", label="sequential − optimal (largest possible saving)")
    ax_saved.set(xlabel="initial p_passable", ylabel="time saved [s]", title="Time saved (Fig. 12)")
    ax_saved.grid(alpha=0.3)
    ax_saved.legend(fontsize=8)
    for strategy in points[0].mission_time:
        ax_ratio.plot(p, [pt.ratio_to_optimal(strategy) for pt in points], marker=".", label=strategy)
    ax_ratio.axhline(1.0, color="k", lw=0.8)
    ax_ratio.set(
        xlabel="initial p_passable",
        ylabel="mean mission time / optimal",
        title="Distance from the limit",
    )
    ax_ratio.grid(alpha=0.3)
    ax_ratio.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
