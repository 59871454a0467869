"""The corridor's missions are what they were: every recorded trace, event for event."""

from __future__ import annotations

import functools
import json
import math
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


#: How far a recorded float may move [relative]. numpy picks its vector kernels by the CPU
#: (AVX-512 or AVX2), and they may round the last bit of an exp, a log or a sum differently:
#: the traces of one machine, re-run on another, differ by a few ulp (seen: 15 of 315
#: missions, each by 1 ulp in c_fp_star and min_c_new). Every event, every decision and every
#: other value must still be the recorded one, and a float may move by no more than this.
FLOAT_TOLERANCE = 1e-12


def same_value(old: Any, new: Any) -> bool:
    """``old`` and ``new`` are one recorded value: equal, floats within the tolerance."""
    if isinstance(old, float) and isinstance(new, float):
        return old == new or math.isclose(old, new, rel_tol=FLOAT_TOLERANCE, abs_tol=1e-300)
    if isinstance(old, list) and isinstance(new, list):
        return len(old) == len(new) and all(map(same_value, old, new))
    if isinstance(old, dict) and isinstance(new, dict):
        return old.keys() == new.keys() and all(same_value(old[k], new[k]) for k in old)
    return type(old) is type(new) and bool(old == new)


def changed_fields(old: dict[str, Any], new: dict[str, Any]) -> dict[str, Any]:
    """The recorded fields whose value differs now (a field may be added, none may change)."""
    missing = object()
    return {
        k: (v, new.get(k, "<missing>"))
        for k, v in old.items()
        if new.get(k, missing) is missing or not same_value(v, new[k])
    }


class TestTheComparison:
    def test_a_float_may_move_by_an_ulp_but_not_by_more_and_nothing_else_may_move(self) -> None:
        x = 46.376573604358065
        assert changed_fields({"c": x, "fss": [x, 1.0]}, {"c": 46.37657360435807, "fss": [x, 1]})
        assert changed_fields({"c": x}, {"c": 46.37657360435807}) == {}
        assert changed_fields({"c": x}, {"c": x * (1 + 1e-9)}) != {}
        assert changed_fields({"n": 3, "s": "a"}, {"n": 3, "s": "a", "new": 1}) == {}
        assert changed_fields({"n": 3}, {"n": 4}) != {}
        assert changed_fields({"n": 3}, {}) != {}
        assert changed_fields({"b": True}, {"b": 1}) != {}


class TestTheCorridorsTraces:
    """Every shipped scenario x strategy x seeds 0-4 gives the recorded trace: every event and
    value, floats within :data:`FLOAT_TOLERANCE` (bit for bit on the machine that recorded it).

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
