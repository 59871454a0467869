"""The executive's one way out for what happens: events, sent to a sink.

The executive knows no trace file: it calls ``sink.event(name, **fields)`` for each event of a
mission. A sink that stamps the mission time ``t`` also has ``with_clock(clock)``, returning a
sink that reads ``clock()`` for each event (:func:`on_mission_clock`). :class:`~pacexec.Trace` is
one sink (JSON lines through structlog); a test or an application may bring any object with
``event``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol, runtime_checkable

from .._model.space import Point
from .criteria import CycleView, Verdict
from .results import CycleRecord

__all__ = [
    "EventSink",
    "NullSink",
    "commit_fields",
    "cycle_fields",
    "cycle_record",
    "on_mission_clock",
]


@runtime_checkable
class EventSink(Protocol):
    """Receives the executive's events, in order."""

    def event(self, name: str, /, **fields: Any) -> None:
        """Record one event named ``name`` with its fields."""


class NullSink:
    """Drops every event (a mission run without a trace)."""

    def event(self, name: str, /, **fields: Any) -> None:
        """Drop the event."""


def on_mission_clock(sink: Any, clock: Callable[[], float]) -> Any:
    """``sink`` stamping each event with ``clock()`` if it can (``with_clock``), else itself."""
    with_clock = getattr(sink, "with_clock", None)
    return sink if with_clock is None else with_clock(clock)


def cycle_fields(view: CycleView[Point], verdict: Verdict, target: Point | None) -> dict[str, Any]:
    """The fields of a ``cycle`` event: the report as read, the situation, and the decision."""
    report = view.report
    return {
        "episode": report.episode,
        "cycle": report.cycle,
        "x": view.position,
        "origin": report.origin,
        "fss": list(report.fss),
        "p_star": report.p_star,
        "min_c_new": report.min_c_new,
        "c_fp_star": report.c_fp_star,
        "fp_star_first": report.fp_star_first,
        "fp_star_hallway": report.fp_star_hallway,
        "c_exp": report.c_exp_next,
        "cycle_time": report.cycle_time,
        "exhausted": report.exhausted,
        "target_min": view.target_min,
        "d_all": view.d_all,
        "d_to_min": view.d_to_min,
        "penalty": view.penalty,
        "case": verdict.case,
        "commit": verdict.commit,
        "target": target,
    }


def cycle_record(
    view: CycleView[Point], verdict: Verdict, target: Point | None, time: float
) -> CycleRecord[Point]:
    """The cycle as the result's cycle log keeps it (for charts such as Fig. 11)."""
    report = view.report
    return CycleRecord(
        episode=report.episode, cycle=report.cycle, time=time, position=view.position,
        fss=report.fss, p_star=report.p_star, target=target, case=verdict.case,
    )  # fmt: skip


def commit_fields(view: CycleView[Point], verdict: Verdict) -> dict[str, Any]:
    """The fields of a ``commit`` event: which cycle decided, by which rule, to look where (or
    to take the hallway without looking: ``hallway``)."""
    report = view.report
    return {
        "episode": report.episode, "cycle": report.cycle, "case": verdict.case,
        "x": view.position, "fp_star_first": report.fp_star_first,
        "c_fp_star": report.c_fp_star, "observe_at": view.observation_point,
        "hallway": view.takes_hallway,
    }  # fmt: skip
