"""The 1-D traces that refactors must keep: every shipped scenario x strategy x seeds 0-4.

Each mission's events are kept at full precision (``repr`` of every float, no rounding), with
its result's summary, one JSON line a mission, in ``traces_1d/<scenario>.jsonl``. A refactor
that changes no decision and no number leaves them equal; new fields may appear in an event,
but no recorded field may change. Record again only for a change meant to alter results:

    python -m tests.integration.traces_1d [NAME ...]  # rewrites tests/integration/traces_1d/

(NAME: a scenario's file stem, e.g. ``default``; all of them when none is given.) Recorded
again for the hallway without looking (docs/model.md section 10): ``default``, ``faults`` and
``tiny``, whose worlds allow it; the paper's four scenarios keep the forced look, and their
recorded fields did not change.
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

from pacexec import load_scenario, run_mission_sync
from pacexec._executive.strategies import STRATEGY_NAMES

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"
FIXTURES = Path(__file__).resolve().parent / "traces_1d"
SEEDS = range(5)


def plain(value: Any) -> Any:
    """``value`` as exact JSON: floats keep every bit (``repr``), non-finite ones as strings."""
    if isinstance(value, bool) or value is None or isinstance(value, int | str):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else repr(value)
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return plain({f.name: getattr(value, f.name) for f in dataclasses.fields(value)})
    if hasattr(value, "item"):  # numpy scalars
        return plain(value.item())
    return str(value)


class RecordingSink:
    """An event sink that keeps every event exactly, with the mission time of each."""

    def __init__(self) -> None:
        self.events: list[dict[str, Any]] = []
        self._clock: Any = None

    def with_clock(self, clock: Any) -> RecordingSink:
        self._clock = clock
        return self

    def event(self, name: str, /, **fields: Any) -> None:
        stamped = {"event": name, **fields}
        if "t" not in stamped and self._clock is not None:
            stamped["t"] = self._clock()
        self.events.append(plain(stamped))


SUMMARY_FIELDS = (
    "strategy",
    "outcome",
    "cause",
    "mission_time",
    "planning_time",
    "idle_time",
    "motion_time",
    "observation_time",
    "true_width",
)


def shipped_scenarios() -> list[Path]:
    return sorted(SCENARIOS.glob("*.yaml"))


def missions(path: Path) -> Iterator[dict[str, Any]]:
    """Every strategy x seed of one scenario, on the virtual clock."""
    scenario = load_scenario(path)
    for strategy in STRATEGY_NAMES:
        for seed in SEEDS:
            sink = RecordingSink()
            result = run_mission_sync(
                scenario, strategy=strategy, clock="virtual", seed=seed, trace=sink
            )
            summary = {name: plain(getattr(result, name)) for name in SUMMARY_FIELDS}
            yield {"strategy": strategy, "seed": seed, "result": summary, "events": sink.events}


def record(names: Sequence[str] = ()) -> None:
    """Record the scenarios ``names`` (file stems), or all when none is given."""
    FIXTURES.mkdir(exist_ok=True)
    for path in shipped_scenarios():
        if names and path.stem not in names:
            continue
        lines = [json.dumps(m, sort_keys=True) for m in missions(path)]
        (FIXTURES / f"{path.stem}.jsonl").write_text("\n".join(lines) + "\n", encoding="utf-8")
        print(f"{path.name}: {len(lines)} missions")


if __name__ == "__main__":
    record(sys.argv[1:])
