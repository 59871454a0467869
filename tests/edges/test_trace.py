"""The trace: structlog JSON lines, byte-identical on the virtual clock, whole lines only."""

from __future__ import annotations

import asyncio
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import structlog
from structlog.testing import capture_logs

from pacexec._clock import run
from pacexec._edges.mission import Mission
from pacexec._edges.scenario import Scenario
from pacexec._edges.trace import FileSink, MemorySink, MissionTime, RoundFloats, Trace, read_trace
from pacexec._executive import EventSink, Executive
from pacexec._model.world import World
from pacexec._planning.report import Planner
from pacexec._robot import SimulatedRobot
from pacexec.testing import ScriptedPlanner
from tests.support import WORLD, report

# A robot at 9 m told at once to execute the incumbent (observe at x*), finding the gate shut.
WHOLE_TRACE = (
    '{"clock":"virtual","consistency":"strict","event":"mission","seed":1,"strategy":"parallel","t":0.0,"true_width":0.5,"x":9.0}\n'
    '{"episode":1,"event":"episode","mu":0.6493305794,"sigma":0.2,"strategy":"parallel","t":0.0,"x":9.0}\n'
    '{"c_exp":0.0,"c_fp_star":40.0,"case":"commit-at-once","commit":true,"cycle":0,"cycle_time":0.25,"d_all":0.0,"d_to_min":1.0,"episode":1,"event":"cycle","exhausted":false,"fp_star_first":10.0,"fp_star_hallway":false,"fss":[],"min_c_new":null,"origin":0.0,"p_star":null,"penalty":0.0,"strategy":"parallel","t":0.25,"target":null,"target_min":10.0,"x":9.0}\n'
    '{"c_fp_star":40.0,"case":"commit-at-once","cycle":0,"episode":1,"event":"commit","fp_star_first":10.0,"hallway":false,"observe_at":10.0,"strategy":"parallel","t":0.25,"x":9.0}\n'
    '{"eta":2.25,"event":"retarget","reason":"observe","speed":0.5,"strategy":"parallel","t":0.25,"target":10.0,"x":9.0}\n'
    '{"event":"arrival","strategy":"parallel","t":2.25,"target":10.0,"x":10.0}\n'
    '{"classification":"impassable","event":"observation","mu":0.5,"s":0.0,"sigma":0.0,"strategy":"parallel","t":4.25,"x":10.0,"z":0.5}\n'
    '{"event":"route","reason":"impassable","route":"detour","strategy":"parallel","t":4.25}\n'
    '{"eta":84.25,"event":"retarget","reason":"detour","speed":0.5,"strategy":"parallel","t":4.25,"target":-30.0,"x":10.0}\n'
    '{"event":"arrival","strategy":"parallel","t":84.25,"target":-30.0,"x":-30.0}\n'
    '{"cause":null,"clock":"virtual","consistency":"strict","cycles":1,"distance":41.0,"episodes":1,"event":"end","idle_time":0.25,"mission_time":84.25,"motion_time":82.0,"observation_time":2.0,"outcome":"normal","planning_time":0.25,"position":-30.0,"route":"detour","route_reason":"impassable","seed":1,"strategy":"parallel","t":84.25,"true_width":0.5,"waiting_time":0.0}\n'
)  # fmt: skip


def short_mission(trace: Trace[Any]) -> None:
    async def main() -> None:
        robot = SimulatedRobot(WORLD, true_width=0.5, rng=np.random.default_rng(0), position=9.0)
        planner = ScriptedPlanner([[report(0, (), 10.0, cycle_time=0.25, c_fp=40.0)]])
        executive = Executive(
            WORLD, robot, planner, "parallel", trace=trace, seed=1, true_width=0.5
        )
        await executive.run()

    run(main())


class TestTrace:
    """One JSON object a line: sorted keys, compact, the loop's time on every event."""

    def test_a_mission_writes_this_whole_trace(self) -> None:
        trace = Trace.in_memory(strategy="parallel")
        short_mission(trace)

        assert isinstance(trace.sink, MemorySink)
        assert trace.sink.text == WHOLE_TRACE

    def test_floats_have_ten_significant_digits_and_infinity_is_null(self) -> None:
        trace = Trace.in_memory()
        trace.event(
            "e", a=1 / 3, b=math.inf, c=-0.0, d=np.float64(2.5), e=(1, 2.0), f=3.5000000000000004
        )

        assert isinstance(trace.sink, MemorySink)
        assert trace.sink.lines == [
            '{"a":0.3333333333,"b":null,"c":0.0,"d":2.5,"e":[1,2.0],"event":"e","f":3.5}'
        ]

    def test_every_event_is_stamped_by_the_clock_unless_it_brings_its_own_time(self) -> None:
        times = iter([1.5, 2.5])
        trace = Trace.in_memory().with_clock(lambda: next(times))
        trace.event("a")
        trace.event("b", t=9.0)
        trace.event("c")

        assert isinstance(trace.sink, MemorySink)
        assert [(e["event"], e["t"]) for e in trace.sink.events] == [
            ("a", 1.5),
            ("b", 9.0),
            ("c", 2.5),
        ]

    def test_bound_context_goes_on_every_event(self) -> None:
        trace = Trace.in_memory(strategy="naive").bind(run=2)
        trace.event("x", value=1)

        assert isinstance(trace.sink, MemorySink)
        assert trace.sink.events == [{"event": "x", "run": 2, "strategy": "naive", "value": 1}]

    def test_two_runs_with_the_same_inputs_give_the_same_bytes(self) -> None:
        texts = []
        for _ in range(2):
            trace = Trace.in_memory()
            run(
                Mission(Scenario(seed=5), strategy="parallel", trace=trace, planner=_scripted).run()
            )
            assert isinstance(trace.sink, MemorySink)
            texts.append(trace.sink.text)

        assert texts[0] == texts[1]
        assert "pid" not in texts[0]
        assert "timestamp" not in texts[0]


def _scripted(world: World, timing: str, scenario: Scenario) -> Planner:
    return ScriptedPlanner(
        [
            [
                report(0, (4.0, 6.0), 10.0, c_exp=3.0, cycle_time=0.5),
                report(1, (6.0,), 6.0, cycle_time=3.0),
            ],
            [report(0, (), 10.0, cycle_time=0.5, episode=2)],
        ]
    )


class TestProcessors:
    """One job a processor: the mission time, the rounding; structlog's own JSON renderer."""

    def test_mission_time_stamps_t_unless_the_event_brings_its_own(self) -> None:
        stamp = MissionTime(lambda: 2.5)

        assert stamp(None, "info", {"event": "a"}) == {"event": "a", "t": 2.5}
        assert stamp(None, "info", {"event": "b", "t": 1.0}) == {"event": "b", "t": 1.0}
        assert MissionTime(None)(None, "info", {"event": "c"}) == {"event": "c"}

    def test_round_floats_rounds_every_float_and_makes_numbers_json_numbers(self) -> None:
        rounded = RoundFloats(3)(
            None, "info", {"a": [1 / 3, {"b": np.float64(-0.0)}], "c": math.nan, "d": np.int64(4)}
        )

        assert rounded == {"a": [0.333, {"b": 0.0}], "c": None, "d": 4}
        assert type(rounded["d"]) is int

    def test_what_json_has_no_type_for_is_written_as_its_string(self) -> None:
        trace = Trace.in_memory()
        trace.event("e", path=Path("/a/b"), names={"x"})

        assert isinstance(trace.sink, MemorySink)
        assert trace.sink.lines == ['{"event":"e","names":"{\'x\'}","path":"/a/b"}']


class TestEventSink:
    """A trace is the executive's event sink, by its shape alone."""

    def test_a_trace_is_an_event_sink(self) -> None:
        sink: EventSink = Trace.in_memory()
        sink.event("e", name="a field may be called name")

        assert isinstance(sink, EventSink)
        assert isinstance(sink, Trace)
        assert isinstance(sink.sink, MemorySink)
        assert sink.sink.events == [{"event": "e", "name": "a field may be called name"}]


class TestStructlogIsolation:
    """pacexec leaves structlog's global configuration alone."""

    def test_tracing_does_not_change_structlogs_configuration(self) -> None:
        before = structlog.get_config()
        short_mission(Trace.in_memory())

        assert structlog.get_config() == before

    def test_an_applications_captured_logs_do_not_receive_pacexec_events(self) -> None:
        trace = Trace.in_memory()
        with capture_logs() as captured:
            structlog.get_logger().info("app event")
            short_mission(trace)

        assert captured == [{"event": "app event", "log_level": "info"}]
        assert isinstance(trace.sink, MemorySink)
        assert len(trace.sink.lines) == 11


class TestFileSink:
    """Each line is written whole and flushed: an interrupted run leaves valid JSON lines."""

    def test_each_event_is_on_disk_at_once_and_the_file_appears_whole(self, tmp_path: Path) -> None:
        path = tmp_path / "trace.jsonl"
        path.write_text("an older trace\n")
        with FileSink(path) as sink:
            trace = Trace(sink)
            trace.event("first", n=1)
            [temp] = tmp_path.glob(".trace.jsonl.*.tmp")
            assert temp.read_text() == '{"event":"first","n":1}\n'
            assert path.read_text() == "an older trace\n"
            trace.event("second", n=2)
        assert read_trace(path) == [{"event": "first", "n": 1}, {"event": "second", "n": 2}]
        assert sorted(p.name for p in tmp_path.iterdir()) == ["trace.jsonl"]

    def test_an_interrupted_mission_leaves_a_valid_trace_ending_in_cancelled(
        self, tmp_path: Path
    ) -> None:
        path = tmp_path / "trace.jsonl"
        robot = SimulatedRobot(WORLD, true_width=0.8, rng=np.random.default_rng(0))
        script = [
            report(0, (4.0,), 10.0, c_exp=2.0, cycle_time=1.0),
            report(1, (4.0,), 10.0, c_exp=2.0, cycle_time=60.0),
        ]
        planner = ScriptedPlanner([script])
        with FileSink(path) as sink:
            executive = Executive(WORLD, robot, planner, "parallel", trace=Trace(sink))

            async def main() -> None:
                task = asyncio.create_task(executive.run())
                await asyncio.sleep(10.0)
                task.cancel()
                with pytest.raises(asyncio.CancelledError):
                    await task

            run(main())

        events = read_trace(path)
        assert [e["event"] for e in events] == [
            "mission",
            "episode",
            "cycle",
            "retarget",
            "stop",
            "end",
        ]
        assert (events[-1]["outcome"], events[-1]["t"]) == ("cancelled", 10.0)
        for line in path.read_text().splitlines():
            json.loads(line)
