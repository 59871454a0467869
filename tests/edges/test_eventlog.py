"""The executive's events through stdlib logging: off by default, one record an event."""

from __future__ import annotations

import logging

import numpy as np
import pytest

import pacexec
from pacexec._edges.eventlog import LoggingSink, Tee, describe


def mission(trace: pacexec.EventSink | None) -> pacexec.MissionResult:
    # As scenarios/default.yaml, 5 m before x*: the robot looks and goes through the gate (from
    # x0 = 0 it would take the hallway at once).
    world = pacexec.World(x0=5.0)

    async def main() -> pacexec.MissionResult:
        robot = pacexec.SimulatedRobot(world, true_width=0.9, rng=np.random.default_rng(0))
        planner = pacexec.AnytimePlanner(world)
        return await pacexec.Executive(world, robot, planner, "parallel", trace=trace).run()

    return pacexec.run(main())


class TestLoggingSink:
    def test_pacexec_logs_nothing_unless_given_a_logging_sink(
        self, caplog: pytest.LogCaptureFixture
    ) -> None:
        with caplog.at_level(logging.DEBUG):
            mission(None)

        assert caplog.records == []

    def test_each_event_is_one_record_with_a_readable_line_and_the_event(
        self, caplog: pytest.LogCaptureFixture
    ) -> None:
        with caplog.at_level(logging.INFO, logger="pacexec"):
            result = mission(pacexec.LoggingSink())

        records = [r for r in caplog.records if r.name == "pacexec"]
        events = [r.pacexec_event for r in records]  # type: ignore[attr-defined]
        assert [e["event"] for e in events][:3] == ["mission", "episode", "cycle"]
        assert events[-1]["event"] == "end"
        assert events[-1]["t"] == result.mission_time
        assert {r.levelno for r in records} == {logging.INFO}
        assert records[-1].getMessage() == (
            f"[{result.mission_time:7.2f} s]           end: normal, route gate, mission "
            f"{result.mission_time:.2f} s"
        )

    def test_a_logger_not_enabled_for_the_level_costs_no_rendering(
        self, caplog: pytest.LogCaptureFixture
    ) -> None:
        with caplog.at_level(logging.WARNING, logger="pacexec"):
            mission(pacexec.LoggingSink())

        assert caplog.records == []

    def test_a_tee_gives_the_trace_and_the_log_the_same_events(
        self, caplog: pytest.LogCaptureFixture
    ) -> None:
        trace = pacexec.Trace.in_memory()
        with caplog.at_level(logging.INFO, logger="pacexec"):
            mission(Tee(trace, LoggingSink()))

        logged = [r.pacexec_event for r in caplog.records]  # type: ignore[attr-defined]
        assert logged == trace.sink.events  # typed: Trace.in_memory() is a Trace[MemorySink]


class TestDescribe:
    def test_an_unknown_event_lists_its_fields(self) -> None:
        assert describe("custom", {"t": 1.0, "a": 2}) == "[   1.00 s]           custom: a=2"
