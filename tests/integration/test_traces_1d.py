"""The corridor's missions are what they were: every recorded trace, event for event."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from .traces_1d import FIXTURES, missions, shipped_scenarios


def recorded(path: Path) -> list[dict[str, Any]]:
    text = (FIXTURES / f"{path.stem}.jsonl").read_text(encoding="utf-8")
    return [json.loads(line) for line in text.splitlines() if line]


def changed_fields(old: dict[str, Any], new: dict[str, Any]) -> dict[str, Any]:
    """The recorded fields whose value differs now (a field may be added, none may change)."""
    return {k: (v, new.get(k, "<missing>")) for k, v in old.items() if new.get(k, object()) != v}


class TestTheCorridorsTraces:
    """Every shipped scenario x strategy x seeds 0-4 gives the recorded trace, bit for bit."""

    @pytest.mark.slow
    @pytest.mark.parametrize("path", shipped_scenarios(), ids=lambda p: p.stem)
    def test_every_mission_of_the_scenario_gives_its_recorded_events_and_result(
        self, path: Path
    ) -> None:
        before = recorded(path)
        now = [json.loads(json.dumps(m)) for m in missions(path)]

        assert [(m["strategy"], m["seed"]) for m in now] == [
            (m["strategy"], m["seed"]) for m in before
        ]
        for old, new in zip(before, now, strict=True):
            where = f"{path.stem} {old['strategy']} seed {old['seed']}"
            assert changed_fields(old["result"], new["result"]) == {}, where
            assert [e["event"] for e in new["events"]] == [e["event"] for e in old["events"]], where
            for i, (old_event, new_event) in enumerate(
                zip(old["events"], new["events"], strict=True)
            ):
                assert changed_fields(old_event, new_event) == {}, f"{where}, event {i}"
