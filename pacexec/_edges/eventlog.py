"""The executive's events as human-readable lines, and through stdlib :mod:`logging`.

pacexec logs nothing by default. A program that embeds it and wants the events in its own logs
gives the executive a :class:`LoggingSink` (or a :class:`Tee` of one and a
:class:`~pacexec.Trace`)::

    logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s")
    sink = pacexec.LoggingSink()                       # the "pacexec" logger, level INFO
    executive = pacexec.Executive(world, robot, planner, "parallel", trace=sink)

Each event becomes one :class:`logging.LogRecord` through structlog's stdlib integration
(:func:`structlog.wrap_logger` around the :class:`logging.Logger`, the trace's own
``MissionTime`` and ``RoundFloats`` processors, never structlog's global configuration): the
message is the line :func:`describe` writes (``[  8.40 s] x=0.00  cycle 0: ...``) and the event
itself, as the trace would write it, is the record's ``pacexec_event`` attribute (a dict), for
a structured handler. ``pacexec -v`` streams the same lines to stderr as a mission runs.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Mapping
from typing import Any

import structlog
from structlog.typing import EventDict, WrappedLogger

from .._executive.events import on_mission_clock
from .run_summary import position
from .trace import MissionTime, RoundFloats

__all__ = ["LoggingSink", "Tee", "describe"]


def _m(value: Any) -> str:
    if value is None:
        return "-"
    return position(tuple(value) if isinstance(value, list) else value)  # a trace's pair


def _fss(points: Any) -> str:
    if not points:
        return "empty"
    count = len(points)
    if isinstance(points[0], list | tuple):  # a map's points: no span on a line
        return f"{count} point{'s' if count != 1 else ''}"
    span = f"{points[0]:g}" if count == 1 else f"{min(points):g}-{max(points):g}"
    return f"{span} ({count} point{'s' if count != 1 else ''})"


def _cycle(f: Mapping[str, Any]) -> str:
    if f.get("case") == "provisional":  # read while driving to a provisional commitment
        decision = f"observe at {_m(f.get('target'))}"
    elif f.get("commit"):
        decision = "commit"
    elif f.get("target") is None:
        decision = "stand"
    else:
        decision = f"head for {_m(f['target'])}"
    return (
        f"cycle {f.get('cycle')}: FSS {_fss(f.get('fss'))}, p* {_m(f.get('p_star'))}, "
        f"C_FP* {_m(f.get('c_fp_star'))}, min C_new {_m(f.get('min_c_new'))}; "
        f"case {f.get('case')} -> {decision}"
    )


_LINES: dict[str, Callable[[Mapping[str, Any]], str]] = {
    "mission": lambda f: (
        f"mission: strategy {f.get('strategy')}"
        + ("" if f.get("consistency") is None else f", consistency {f['consistency']}")
        + f", {f.get('clock')} clock"
    ),
    "episode": lambda f: (
        f"episode {f.get('episode')}: belief mu {f.get('mu', 0):.3f} m, sigma "
        f"{f.get('sigma', 0):.3f} m"
    ),
    "cycle": _cycle,
    "retarget": lambda f: (
        f"move to {_m(f.get('target'))} ({f.get('reason')}), arriving at {_m(f.get('eta'))} s"
    ),
    "arrival": lambda f: f"arrived (target {_m(f.get('target'))})",
    "stop": lambda f: f"stop ({f.get('reason')})",
    "commit": lambda f: (
        f"commit (case {f.get('case')}): "
        + (
            "take the hallway without looking"
            if f.get("hallway")
            else f"observe at {_m(f.get('observe_at'))}"
        )
    ),
    "recommit": lambda f: (
        f"recommit: observe at {_m(f.get('observe_at'))} instead of {_m(f.get('was'))}"
    ),
    "observation": lambda f: (
        f"observation: z={f.get('z', 0):.3f} m -> {f.get('classification')} "
        f"(mu {f.get('mu', 0):.3f}, sigma {f.get('sigma', 0):.3f})"
    ),
    "observation-failed": lambda f: (
        f"observation failed (try {f.get('attempt')} of {f.get('tries')}): {f.get('error')}"
    ),
    "preparation": lambda f: (
        f"preparation ran {f.get('began', 0):.2f}-{f.get('ended', 0):.2f} s: "
        f"{f.get('evaluations')} evaluations, {f.get('bins')} bins"
    ),
    "prepared": lambda f: f"prepared: z={f.get('z', 0):.3f} m -> hint {_m(f.get('hint'))}",
    "prepared-episode": lambda f: (
        f"episode {f.get('episode')} starts from the prepared hint {_m(f.get('hint'))}"
    ),
    "fallback": lambda f: f"fallback: the feasible plan, observe at {_m(f.get('target'))}",
    "route": lambda f: f"route {f.get('route')} ({f.get('reason')})",
    "blocked": lambda _f: "blocked at the gate: it is too narrow",
    "stop-failed": lambda f: f"stop failed ({f.get('reason')}): {f.get('error')}",
    "end": lambda f: (
        f"end: {f.get('outcome')}, route {f.get('route') or '-'}, mission "
        f"{_m(f.get('mission_time'))} s" + (f" ({f['cause']})" if f.get("cause") else "")
    ),
}

_QUIET = frozenset({"event", "t", "x"})


def describe(name: str, fields: Mapping[str, Any]) -> str:
    """One line for the event ``name``: its mission time ``t``, the robot's ``x``, what it says.

    Events it does not know are written ``name: key=value ...``.
    """
    head = f"[{fields['t']:7.2f} s] " if isinstance(fields.get("t"), int | float) else ""
    x = fields.get("x")
    if isinstance(x, int | float):
        where = f"x={x:6.2f}  "
    elif isinstance(x, list | tuple) and len(x) == 2:  # a map's point
        where = f"({x[0]:5.2f}, {x[1]:5.2f})  "
    else:
        where = " " * 10
    line = _LINES.get(name)
    if line is not None:
        text = line(fields)
    else:
        rest = " ".join(f"{k}={v}" for k, v in fields.items() if k not in _QUIET)
        text = f"{name}: {rest}" if rest else name
    return head + where + text


def _to_log_kwargs(_logger: WrappedLogger, _method: str, event_dict: EventDict) -> EventDict:
    """Final processor: the human line as the message, the event as ``pacexec_event``."""
    name = event_dict.pop("event")
    record = {"event": name, **event_dict}
    return {"msg": describe(name, record), "extra": {"pacexec_event": record}}


class LoggingSink:
    """An event sink that sends each event to a stdlib :class:`logging.Logger`, one record each.

    ``logger`` defaults to ``logging.getLogger("pacexec")``; every event is logged at ``level``
    (INFO). ``clock`` stamps ``t`` (the executive sets the mission time through
    :meth:`with_clock`). ``context`` is bound to every event. Nothing is configured globally:
    handlers, levels and formats stay the program's.
    """

    def __init__(
        self,
        logger: logging.Logger | None = None,
        *,
        level: int = logging.INFO,
        clock: Callable[[], float] | None = None,
        **context: Any,
    ) -> None:
        self.logger = logging.getLogger("pacexec") if logger is None else logger
        self.level = level
        self._clock = clock
        self._context = dict(context)
        self._log: Any = structlog.wrap_logger(
            self.logger,
            processors=[MissionTime(clock), RoundFloats(), _to_log_kwargs],
            wrapper_class=structlog.stdlib.BoundLogger,
            context_class=dict,
            cache_logger_on_first_use=False,
        ).bind(**self._context)

    def with_clock(self, clock: Callable[[], float]) -> LoggingSink:
        """The same logger, stamping ``t`` from ``clock``."""
        return LoggingSink(self.logger, level=self.level, clock=clock, **self._context)

    def event(self, name: str, /, **fields: Any) -> None:
        """Log one event (nothing is rendered unless the logger is enabled for the level)."""
        if self.logger.isEnabledFor(self.level):
            self._log.log(self.level, name, **fields)


class Tee:
    """An event sink that hands every event to each of ``sinks`` in turn (a trace and a log)."""

    def __init__(self, *sinks: Any) -> None:
        self.sinks = sinks

    def with_clock(self, clock: Callable[[], float]) -> Tee:
        """Each sink that stamps the mission time, told the clock; the others as they are."""
        return Tee(*(on_mission_clock(sink, clock) for sink in self.sinks))

    def event(self, name: str, /, **fields: Any) -> None:
        """Give the event to every sink."""
        for sink in self.sinks:
            sink.event(name, **fields)
