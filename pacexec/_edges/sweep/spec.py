"""What a sweep runs: its p values, its tasks, and the fingerprint that guards a resume."""

from __future__ import annotations

import functools
import hashlib
import json
import math
from dataclasses import dataclass
from importlib.metadata import version
from pathlib import Path

from ..._errors import ScenarioError, excerpt
from ..._executive import STRATEGY_NAMES
from ..scenario import Scenario

__all__ = [
    "DEFAULT_P",
    "MAX_TASKS",
    "PAPER_STRATEGIES",
    "RESULTS_FORMAT",
    "STRATEGY_NAMES",
    "SweepSpec",
    "SweepTask",
    "parse_p_range",
]

#: Bumped when the meaning of a stored task result changes; a resume with another version refuses.
RESULTS_FORMAT = 4

#: The p values of ``--p`` by default: the paper's Fig. 12 axis.
DEFAULT_P = "0.05:0.95:0.05"

#: The paper's strategies and the references: what :class:`SweepSpec` runs by default (so the
#: stored sweeps of ``benchmarks/fig12.py`` stay valid); ``pacexec sweep`` runs every built-in
#: strategy (:data:`STRATEGY_NAMES`) by default.
PAPER_STRATEGIES: tuple[str, ...] = ("parallel", "sequential", "oracle", "naive")

#: The most tasks (p values x samples) one sweep may have: ten times the README's headline
#: sweep of 19 x 500 and more. Each task's result is held in memory (about 2 kB).
MAX_TASKS = 100_000


def parse_p_range(text: str) -> tuple[float, ...]:
    """``"0.05:0.95:0.05"`` (start:stop:step, stop included) or ``"0.1,0.4"`` -> the p values."""
    try:
        if ":" in text:
            start, stop, step = (float(part) for part in text.split(":"))
            if not (math.isfinite(start) and math.isfinite(stop) and math.isfinite(step)):
                raise ValueError  # inf or nan: no count of p values
            if not step > 0.0 or stop < start:
                raise ValueError
            count = math.floor((stop - start) / step + 1e-9) + 1
            if count > MAX_TASKS:
                raise OverflowError(count)
            # Rounding to 10 decimals keeps 0.05 * 3 from printing as 0.15000000000000002.
            values = tuple(round(start + i * step, 10) for i in range(count))
        else:
            values = tuple(float(part) for part in text.split(","))
    except OverflowError as exc:
        raise ScenarioError(
            "--p", f"{excerpt(text)} gives {exc.args[0]:.3g} p values; expected at most "
            f"{MAX_TASKS:,} tasks in all (a larger step)",
        ) from None  # fmt: skip
    except ValueError:
        raise ScenarioError(
            "--p",
            f"expected start:stop:step (step > 0, stop >= start) or a comma-separated "
            f"list, got {excerpt(text)}",
        ) from None
    bad = [v for v in values if not 0.0 < v < 1.0]
    if bad or not values:
        raise ScenarioError(
            "--p", f"every p must lie strictly between 0 and 1, got {excerpt(text)}"
        )
    if len(set(values)) != len(values):
        raise ScenarioError("--p", f"p values must be distinct, got {excerpt(text)}")
    # The tables and the CSV label rows with :g (6 digits): two rows must not share a label.
    labels: dict[str, float] = {}
    for value in values:
        if f"{value:g}" in labels:
            raise ScenarioError(
                "--p",
                f"{labels[f'{value:g}']!r} and {value!r} both print as {value:g}; expected p "
                "values that differ in their first 6 digits",
            )
        labels[f"{value:g}"] = value
    return values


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
    strategies: tuple[str, ...] = PAPER_STRATEGIES
    """By default the paper's four (:data:`PAPER_STRATEGIES`); any of the built-in ones."""

    def __post_init__(self) -> None:
        if self.samples < 1:
            raise ScenarioError("--samples", f"must be at least 1, got {self.samples}")
        if len(self.p_values) * self.samples > MAX_TASKS:
            raise ScenarioError(
                "--samples",
                f"{len(self.p_values)} p values x {self.samples:,} worlds = "
                f"{len(self.p_values) * self.samples:,} tasks; expected at most {MAX_TASKS:,} "
                "(fewer samples or p values)",
            )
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
        """A digest of everything but p and N that decides a task's result (refuses a resume).

        That is the scenario (its ``planner.data`` by the file's contents, not its path), the
        seed, the strategies, pacexec's version and a digest of its code and shipped data
        (:func:`code_digest`), so that a store cannot mix the results of two data sets or of
        two builds of one version. pacexec's version comes from the installed distribution's
        metadata, not from the package root: nothing inside the package imports ``pacexec``.
        """
        data = self.scenario.planner.data
        document = {
            "format": RESULTS_FORMAT,
            "pacexec": version("pacexec"),
            "code": code_digest(),
            "data": None if data is None else _file_digest(Path(data)),
            "scenario": _identity(self.scenario),
            "seed": self.seed,
            "strategies": sorted(self.strategies),
        }
        text = json.dumps(document, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def _identity(scenario: Scenario) -> dict[str, object]:
    """The scenario's part of the fingerprint: its neutral form's fields, less a consistency
    criterion left to the strategies (the field's default, which the fields of a scenario
    written before it existed hash as)."""
    document: dict[str, object] = _neutral(scenario).model_dump(mode="json")
    if document.get("consistency") is None:
        del document["consistency"]
    return document


def _neutral(scenario: Scenario) -> Scenario:
    """The scenario without what a sweep does not use (p, seed, width, clock, strategy...).

    ``planner.data`` goes too: the fingerprint holds its contents' digest instead.
    """
    return scenario.with_p_passable(0.5).model_copy(
        update={
            "seed": 0,
            "true_width": None,
            "clock": "virtual",
            "strategy": "parallel",
            "description": "",
            "planner": scenario.planner.model_copy(update={"data": None}),
        }
    )


#: The package's root folder: its code and its shipped data set.
_PACKAGE = Path(__file__).resolve().parents[2]


@functools.cache
def code_digest() -> str:
    """A digest of pacexec's code and shipped data (every file of the package but caches).

    Read once a process (about 60 files, 0.4 MB): a change to the planner within one version
    is another sweep.
    """
    digest = hashlib.sha256()
    files = sorted(
        path
        for path in _PACKAGE.rglob("*")
        if path.is_file() and "__pycache__" not in path.parts and path.suffix != ".pyc"
    )
    for path in files:
        digest.update(path.relative_to(_PACKAGE).as_posix().encode() + b"\0")
        digest.update(hashlib.sha256(path.read_bytes()).digest())
    return digest.hexdigest()[:16]


def _file_digest(path: Path) -> str:
    """The digest of a file's contents (a data set, validated and bounded when loaded)."""
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()[:16]
    except OSError as exc:
        raise ScenarioError("planner.data", f"cannot read {path}: {exc.strerror}") from None
