"""Determinism under load: the same inputs give the same trace bytes, alone or side by side.

Missions of ``scenarios/tiny.yaml`` (a few cycles, milliseconds each on the virtual clock) with
the real planner: forty repetitions of each strategy, and many missions gathered on one
:class:`~pacexec.VirtualEventLoop` next to other busy tasks.
"""

from __future__ import annotations

import asyncio
from pathlib import Path

import pytest

from pacexec import (
    STRATEGIES,
    MemorySink,
    Mission,
    MissionResult,
    Scenario,
    Trace,
    load_scenario,
    run,
)

pytestmark = pytest.mark.slow  # a few seconds each (subprocesses, missions): scheduled first

TINY = load_scenario(Path(__file__).resolve().parent.parent / "scenarios" / "tiny.yaml")
FAULTY = TINY.model_validate(
    {
        **TINY.model_dump(),
        "faults": {
            "rules": [
                {"call": "observe", "probability": 0.3},
                {"call": "move_to", "probability": 0.2, "effect": "delay", "delay": 0.05},
                {"call": "position", "probability": 0.01, "effect": "drop"},
            ]
        },
    }
)
JOBS = [(TINY, strategy, seed) for strategy in STRATEGIES for seed in range(4)]
Job = tuple[Scenario, str, int]


def mission(scenario: Scenario, strategy: str, seed: int) -> tuple[Mission, MemorySink]:
    sink = MemorySink()
    return Mission(scenario, strategy=strategy, seed=seed, trace=Trace(sink)), sink


def alone(scenario: Scenario, strategy: str, seed: int) -> tuple[MissionResult, str]:
    """One mission on its own loop: its result and its trace's text."""
    job, sink = mission(scenario, strategy, seed)
    return run(job.run()), sink.text


def side_by_side(
    jobs: list[Job], delays: list[float] | None = None, *, busy: bool = False
) -> list[tuple[MissionResult, str]]:
    """The missions gathered on one loop, each started after its delay, with busy neighbours."""
    missions = [mission(*job) for job in jobs]
    delays = [0.0] * len(jobs) if delays is None else delays

    async def start(job: Mission, delay: float) -> MissionResult:
        await asyncio.sleep(delay)
        return await job.run()

    async def chatter(period: float) -> None:
        while True:  # noqa: ASYNC110 (busy on purpose: timers at other instants)
            await asyncio.sleep(period)

    async def main() -> list[MissionResult]:
        neighbours = [asyncio.create_task(chatter(p)) for p in (0.001, 0.013)] if busy else []
        results = await asyncio.gather(
            *(start(m, d) for (m, _), d in zip(missions, delays, strict=True))
        )
        for task in neighbours:
            task.cancel()
        return results

    results = run(main())
    return [(result, sink.text) for result, (_, sink) in zip(results, missions, strict=True)]


class TestRepetition:
    """Forty runs with the same seed write the same bytes.

    What a repetition can catch is state one run leaves for the next (a cache, a global, a
    generator not passed down): that shows from the second run on, so forty runs (a hundred
    before the suite had to fit its five minutes) check the same thing."""

    @pytest.mark.parametrize("strategy", list(STRATEGIES))
    def test_forty_missions_give_byte_identical_traces(self, strategy: str) -> None:
        traces = {alone(TINY, strategy, 7)[1] for _ in range(40)}

        assert len(traces) == 1
        assert traces.pop().count("\n") >= 8

    def test_missions_with_random_faults_repeat_too(self) -> None:
        runs = [alone(FAULTY, strategy, 1) for strategy in STRATEGIES for _ in range(10)]

        assert len({text for _, text in runs}) == len(STRATEGIES)
        assert any("observation-failed" in text for _, text in runs)


@pytest.fixture(scope="module")
def solo() -> list[tuple[MissionResult, str]]:
    """Every job of ``JOBS`` alone, each on its own loop (run once for the tests that compare
    with it: a mission alone is what TestRepetition shows to repeat exactly)."""
    return [alone(*job) for job in JOBS]


class TestSideBySide:
    """Missions gathered on one loop do not disturb each other."""

    def test_missions_started_together_end_exactly_as_they_do_alone(
        self, solo: list[tuple[MissionResult, str]]
    ) -> None:
        together = side_by_side(JOBS, busy=True)

        assert together == solo

    def test_missions_started_at_other_instants_write_the_same_traces(
        self, solo: list[tuple[MissionResult, str]]
    ) -> None:
        delays = [0.37 * i for i in range(len(JOBS))]
        together = side_by_side(JOBS, delays, busy=True)

        assert [text for _, text in together] == [text for _, text in solo]

        def outline(result: MissionResult) -> tuple[object, ...]:
            return (result.outcome, result.route, result.cycles, len(result.observations))

        assert [outline(r) for r, _ in together] == [outline(r) for r, _ in solo]
        assert [r.mission_time for r, _ in together] == pytest.approx(
            [r.mission_time for r, _ in solo], abs=1e-9
        )

    def test_a_hundred_copies_of_one_mission_at_once_all_match_it_alone(self) -> None:
        together = side_by_side([(TINY, "parallel", 1)] * 100)

        assert {text for _, text in together} == {alone(TINY, "parallel", 1)[1]}

    def test_a_mission_with_faults_leaves_its_neighbours_alone(self) -> None:
        jobs = [(FAULTY, "parallel", 0), (TINY, "parallel", 0), (FAULTY, "naive", 1)]
        jobs += [(TINY, "naive", 1)]
        together = side_by_side(jobs, busy=True)

        assert together == [alone(*job) for job in jobs]
        assert together[0][1] != together[1][1]
