"""Helpers shared by the benchmark scripts: the machine they ran on, small PNGs, t intervals."""

from __future__ import annotations

import csv
import io
import math
import os
import platform
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np


def machine() -> str:
    """One line naming the machine: the cores this process may use, Python, the platform."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return (
        f"{cores} cores available, Python {platform.python_version()}, "
        f"{platform.system()} {platform.machine()}"
    )


def save_png(fig: Any, path: Path, *, dpi: int = 110) -> Path:
    """Save a matplotlib figure as a small PNG: rendered at ``dpi``, quantised to 128 colours."""
    from PIL import Image

    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    buffer.seek(0)
    with Image.open(buffer) as image:
        image.convert("RGB").quantize(colors=128).save(path, optimize=True)
    return path


def half_width(values: Any, level: float = 0.95) -> float:
    """The t-based half-width of the ``level`` confidence interval of the mean of ``values``
    (Student's t with n - 1 degrees of freedom, so it holds at every n; nan below n = 2)."""
    from scipy.stats import t as student

    array = np.asarray(values, dtype=np.float64)
    n = len(array)
    if n < 2:
        return math.nan
    return float(student.ppf(0.5 + level / 2, n - 1) * np.std(array, ddof=1) / math.sqrt(n))


def write_rows(path: Path, rows: Sequence[Mapping[str, Any]]) -> None:
    """Write ``rows`` (dicts with the same keys, in order) to the CSV file ``path``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="", encoding="utf-8") as out:
        writer = csv.DictWriter(out, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def print_cost(began: float, cpu: float) -> None:
    """Print the wall time since ``began`` (``time.perf_counter()``) and the CPU time since
    ``cpu`` (``time.process_time()``) of this process and its joined workers."""
    children = sum(os.times()[2:4])  # the workers, once their pool has joined them
    print(
        f"{time.perf_counter() - began:.0f} s wall, "
        f"{children + time.process_time() - cpu:.0f} s of CPU (this process and its workers)"
    )


def sweep_worlds_paired(
    scenario: Any, p: float, samples: int, make: Callable[[], Sequence[Any]]
) -> tuple[np.ndarray, np.ndarray, list[bool]]:
    """Mission and idle times (samples x strategies) of the strategies ``make()`` builds, one
    fresh set a world (criteria may keep state), in the sweep's worlds at ``p`` (``task_world``,
    seed 0: the worlds ``pacexec sweep`` meets with that N), and whether each world's gate is
    passable. Paired: every strategy meets the same worlds."""
    from pacexec import run_mission_sync
    from pacexec._edges.sweep import SweepSpec, SweepTask, task_world

    spec = SweepSpec(scenario, (p,), samples, strategies=("hiding",))
    times: list[list[float]] = []
    idle: list[list[float]] = []
    passable: list[bool] = []
    for sample in range(samples):
        world, width, _ = task_world(spec, SweepTask(p, sample))
        passable.append(width > world.robot_width)
        results = [run_mission_sync(world, strategy=s, clock="virtual") for s in make()]
        times.append([r.mission_time for r in results])
        idle.append([r.idle_time for r in results])
    return np.array(times, dtype=np.float64), np.array(idle, dtype=np.float64), passable


def paired_cell(values: Any) -> str:
    """A paired difference as a table cell: mean ± 95 % t half-width, * when beyond it."""
    from pacexec._edges.sweep import MeanCI

    ci = MeanCI.of(np.asarray(values, dtype=np.float64).tolist())
    mark = "*" if abs(ci.mean) > ci.half_width else ""
    return f"{ci.mean:+.3f} ± {ci.half_width:.3f}{mark}"


def commitment_before_the_rule(view: Any) -> Any:
    """:func:`pacexec.hiding_commitment` as it was before this round's rule for short motions:
    in a partial report of a sliced cycle 0 any motion at all counts as the robot advancing
    (``slice-move``), however short. Kept so that the figures measured with it reproduce."""
    from pacexec import Verdict, hiding_commitment

    report = view.report
    if (
        report.pending
        and report.cycle == 0
        and not view.settled
        and not view.world.same_point(view.position, view.target_min)
    ):
        return Verdict(False, "slice-move")
    return hiding_commitment(view)
