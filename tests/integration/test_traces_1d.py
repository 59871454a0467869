"""The corridor's missions are what they were: every recorded trace, event for event."""

from __future__ import annotations

import functools
import json
from pathlib import Path
from typing import Any

import pytest

from pacexec._executive.strategies import STRATEGY_NAMES

from . import traces_1d
from .traces_1d import FIXTURES, SEEDS, missions, shipped_scenarios


@functools.cache
def recorded(path: Path) -> list[dict[str, Any]]:
    text = (FIXTURES / f"{path.stem}.jsonl").read_text(encoding="utf-8")
    return [json.loads(line) for line in text.splitlines() if line]


def changed_fields(old: dict[str, Any], new: dict[str, Any]) -> dict[str, Any]:
    """The recorded fields whose value differs now (a field may be added, none may change)."""
    return {k: (v, new.get(k, "<missing>")) for k, v in old.items() if new.get(k, object()) != v}


class TestTheCorridorsTraces:
    """Every shipped scenario x strategy x seeds 0-4 gives the recorded trace, bit for bit.

    One test a mission (scenario x strategy x seed), so that parallel workers share them out;
    together they compare every recorded mission, as one test a scenario did.
    """

    @pytest.mark.parametrize("path", shipped_scenarios(), ids=lambda p: p.stem)
    def test_each_scenario_records_every_strategy_and_seed_in_order(self, path: Path) -> None:
        assert [(m["strategy"], m["seed"]) for m in recorded(path)] == [
            (strategy, seed) for strategy in STRATEGY_NAMES for seed in SEEDS
        ]

    @pytest.mark.slow
    @pytest.mark.parametrize("seed", SEEDS)
    @pytest.mark.parametrize("strategy", STRATEGY_NAMES)
    @pytest.mark.parametrize("path", shipped_scenarios(), ids=lambda p: p.stem)
    def test_every_mission_of_the_scenario_gives_its_recorded_events_and_result(
        self, path: Path, strategy: str, seed: int, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        before = [m for m in recorded(path) if (m["strategy"], m["seed"]) == (strategy, seed)]
        # The recorder's own loop (traces_1d.missions), over this one strategy and seed.
        monkeypatch.setattr(traces_1d, "STRATEGY_NAMES", (strategy,))
        monkeypatch.setattr(traces_1d, "SEEDS", (seed,))
        now = [json.loads(json.dumps(m)) for m in missions(path)]

        assert [(m["strategy"], m["seed"]) for m in now] == [
            (m["strategy"], m["seed"]) for m in before
        ]
        assert len(now) == 1
        for old, new in zip(before, now, strict=True):
            where = f"{path.stem} {old['strategy']} seed {old['seed']}"
            assert changed_fields(old["result"], new["result"]) == {}, where
            assert [e["event"] for e in new["events"]] == [e["event"] for e in old["events"]], where
            for i, (old_event, new_event) in enumerate(
                zip(old["events"], new["events"], strict=True)
            ):
                assert changed_fields(old_event, new_event) == {}, f"{where}, event {i}"
