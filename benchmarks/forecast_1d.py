"""What the executive's forecast changes in the 1-D missions, against the planner's old guess.

Usage: ``.venv/bin/python benchmarks/forecast_1d.py``

A sliced refinement cycle refines first the least-C_new candidate the robot will not pass
during its slice. Before the forecast the planner guessed that the robot drives on at v_max
(as far as the slice lasts); now the executive says where it heads (its motion target, where
it stops) and at what speed (:class:`~pacexec.Forecast`). This runs the recorded missions of
``tests/integration/test_traces_1d.py`` (every shipped scenario x strategy x seeds 0-4, on
the virtual clock) and, at each choice of a refinement slice, also makes the choice the old
guess would have made (no forecast: on at v_max towards the exact point). Printed: the
choices, the forecasts they were made with (heading ahead / at the robot / standing / back),
how many choices differ, and how many of those were in a slice whose report the executive
read (the others were cut off: it committed on the report before).
"""

from __future__ import annotations

import asyncio
import collections
import time
from pathlib import Path

from pacexec import load_scenario, run_mission_sync
from pacexec._executive.strategies import STRATEGY_NAMES
from pacexec._planning.episode import EpisodeState
from pacexec._planning.hiding import refining
from pacexec._planning.report import CycleReport

ROOT = Path(__file__).resolve().parent.parent
SEEDS = range(5)


def main() -> None:
    counts: collections.Counter[str] = collections.Counter()
    choose = refining.RefinementCycle.next
    step = refining.SlicedRefinement.step
    differs = {"now": False}

    def next_candidate(self: refining.RefinementCycle[float], state: EpisodeState[float]) -> int:
        told = state.forecast
        if told is None:
            counts["forecast: none"] += 1
        elif told.heading is None:
            counts["forecast: standing"] += 1
        else:
            side = "ahead" if told.heading > state.position else "at or behind"
            counts[f"forecast: heading {side}"] += 1
        chosen = choose(self, state)
        state.forecast = None  # the old guess
        guessed = choose(self, state)
        state.forecast = told
        differs["now"] = chosen != guessed
        counts["choices"] += 1
        counts["choices that differ"] += differs["now"]
        return chosen

    async def reported_step(
        self: refining.SlicedRefinement[float], state: EpisodeState[float]
    ) -> CycleReport[float]:
        differs["now"] = False
        try:
            report = await step(self, state)
        except asyncio.CancelledError:
            counts["slices cut off"] += 1
            counts["slices cut off whose choice differs"] += differs["now"]
            raise
        counts["slices reported"] += 1
        counts["slices reported whose choice differs"] += differs["now"]
        return report

    refining.RefinementCycle.next = next_candidate  # type: ignore[method-assign, assignment]
    refining.SlicedRefinement.step = reported_step  # type: ignore[method-assign, assignment]
    began = time.perf_counter()
    missions = 0
    for path in sorted((ROOT / "scenarios").glob("*.yaml")):
        scenario = load_scenario(path)
        for strategy in STRATEGY_NAMES:
            for seed in SEEDS:
                run_mission_sync(scenario, strategy=strategy, clock="virtual", seed=seed)
                missions += 1
    print(f"{missions} missions, {time.perf_counter() - began:.0f} s")
    for name, count in sorted(counts.items()):
        print(f"  {name}: {count}")


if __name__ == "__main__":
    main()
