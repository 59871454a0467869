"""The mission trace: structlog events rendered as JSON lines, byte-identical run to run.

pacexec never touches structlog's global configuration (an application embedding pacexec keeps
its own logging as it is): each :class:`Trace` wraps its own sink with its own processors
through :func:`structlog.wrap_logger`. The executive sees a trace only as an event sink (an
object with ``event(name, **fields)``); the rest is structlog's usual chain, one job a step:

1. :class:`MissionTime` adds ``t``, the mission time [s] read from the running loop (on the
   virtual clock two runs with the same inputs therefore give the same bytes: there is no
   wall-clock timestamp, PID or host name);
2. :class:`RoundFloats` writes floats with at most :data:`FLOAT_DIGITS` significant digits, so
   that ``3.5000000000000004`` is written ``3.5``, and non-finite floats (``min_c_new`` of an
   empty FSS is ``inf``) as ``null``;
3. structlog's :class:`~structlog.processors.JSONRenderer` renders one JSON object with sorted
   keys and compact separators.

Each line is written whole and flushed at once, so a trace cut short by an interrupted run is
still valid JSON lines. A :class:`FileSink` writes them to a temporary file beside its path,
renamed onto the path when the sink closes (also after Ctrl-C); a failed write is kept in
:attr:`FileSink.error` for the caller, never raised into the mission.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping
from pathlib import Path
from types import TracebackType
from typing import Any, Generic, Protocol, Self, TypeVar

import structlog
from structlog.typing import EventDict, Processor, WrappedLogger

from .outputs import AtomicOutput

__all__ = [
    "FLOAT_DIGITS",
    "FileSink",
    "MemorySink",
    "MissionTime",
    "RoundFloats",
    "Trace",
    "TraceSink",
    "read_trace",
]

#: Significant digits of the floats in a trace.
FLOAT_DIGITS = 10


class TraceSink(Protocol):
    """Where rendered trace lines go: one call per line, without the newline."""

    def write_line(self, line: str) -> None:
        """Take one whole line (a JSON object), without its newline."""
        ...


class MemorySink:
    """Keeps the lines in memory (tests, and callers that want the trace as data)."""

    def __init__(self) -> None:
        self.lines: list[str] = []

    def write_line(self, line: str) -> None:
        self.lines.append(line)

    @property
    def events(self) -> list[dict[str, Any]]:
        """The lines parsed back into dicts."""
        return [json.loads(line) for line in self.lines]

    @property
    def text(self) -> str:
        """The trace as it would be in a file."""
        return "".join(line + "\n" for line in self.lines)


class FileSink:
    """Writes lines to a text file, flushing each whole line as soon as it is written.

    A regular file is written atomically (:class:`~pacexec._edges.outputs.AtomicOutput`): the
    lines go to a temporary file beside ``path``, moved onto it by :meth:`close`, so the file
    appears whole, also after an interrupted run (every line written so far). A device or a
    FIFO (``/dev/stdout``) is written in place.

    A failed write (a full disk, ``/dev/full``) does not reach the mission: the sink keeps the
    error in :attr:`error`, drops the lines that follow and leaves ``path`` as it was; the
    caller reports it after the mission. :attr:`lines` counts the lines written.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._output = AtomicOutput(self.path, newline="\n")
        self.error: OSError | None = None
        self.lines = 0

    def write_line(self, line: str) -> None:
        if self.error is not None:
            return
        try:  # one write of the whole line, then flush: the file holds whole lines only
            self._output.file.write(line + "\n")
            self._output.file.flush()
        except OSError as exc:
            self._fail(exc)
        else:
            self.lines += 1

    def close(self) -> None:
        if self.error is not None:
            return
        try:
            self._output.commit()
        except OSError as exc:
            self._fail(exc)

    def _fail(self, exc: OSError) -> None:
        self.error = exc
        self._output.discard()

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


class _SinkLogger:
    """The structlog "wrapped logger": every log method writes the rendered line to the sink."""

    def __init__(self, sink: TraceSink) -> None:
        self._sink = sink

    def msg(self, message: str) -> None:
        self._sink.write_line(message)

    info = debug = warning = error = critical = msg


class MissionTime:
    """Processor: stamps ``t`` from ``clock`` on every event that does not bring its own.

    structlog's ``TimeStamper`` for the mission's clock: the running loop's time, not the
    wall's, so a virtual run is reproducible. Without a clock it passes events on unchanged.
    """

    __slots__ = ("clock",)

    def __init__(self, clock: Callable[[], float] | None) -> None:
        self.clock = clock

    def __call__(self, _logger: WrappedLogger, _method: str, event_dict: EventDict) -> EventDict:
        if "t" not in event_dict and self.clock is not None:
            event_dict["t"] = self.clock()
        return event_dict


class RoundFloats:
    """Processor: every float, however deeply nested, to ``digits`` significant digits.

    Rounding hides the last bits of float arithmetic (``3.5000000000000004`` becomes ``3.5``)
    that would make traces differ between numerically equal runs. Non-finite floats become
    None (JSON has no infinity), ``-0.0`` becomes ``0.0``, numpy scalars become Python numbers
    (so they are rounded too), tuples become lists and mapping keys strings. Anything else is
    left to the renderer (which writes it as ``str``).
    """

    __slots__ = ("digits",)

    def __init__(self, digits: int = FLOAT_DIGITS) -> None:
        self.digits = digits

    def __call__(self, _logger: WrappedLogger, _method: str, event_dict: EventDict) -> EventDict:
        return {str(key): self._value(value) for key, value in event_dict.items()}

    def _value(self, value: Any) -> Any:
        if isinstance(value, bool) or value is None or isinstance(value, int | str):
            return value
        if isinstance(value, float):
            if not math.isfinite(value):
                return None
            rounded = float(f"{value:.{self.digits}g}")
            return 0.0 if rounded == 0.0 else rounded  # no "-0.0"
        if isinstance(value, Mapping):
            return {str(k): self._value(v) for k, v in value.items()}
        if isinstance(value, list | tuple):
            return [self._value(v) for v in value]
        if hasattr(value, "item"):  # numpy scalars
            return self._value(value.item())
        return value


#: One compact JSON object a line, keys sorted; ``str`` for what JSON has no type for.
_RENDER_JSON = structlog.processors.JSONRenderer(
    sort_keys=True, separators=(",", ":"), allow_nan=False, default=str
)


SinkT = TypeVar("SinkT", bound=TraceSink)


class Trace(Generic[SinkT]):
    """A structured trace of one or more missions: an event sink of the executive.

    It is generic in its sink, so ``Trace.in_memory().sink`` is typed a :class:`MemorySink`
    and its ``events`` (the events as dicts) and ``lines`` read back without a cast; a trace
    file reads back with :func:`read_trace`.

    It has the one method of :class:`~pacexec.EventSink` (:meth:`event`), so the executive
    needs to know nothing else of it; :meth:`with_clock` is how it learns the mission time.

    ``clock`` gives the time stamped on each event as ``t`` unless the event brings its own;
    the executive sets it to the mission time of the running loop (:meth:`with_clock`).
    ``context`` is bound to every event (the CLI binds ``strategy`` when it traces several).
    """

    def __init__(
        self,
        sink: SinkT,
        *,
        clock: Callable[[], float] | None = None,
        **context: Any,
    ) -> None:
        self.sink = sink
        self._clock = clock
        self._context = dict(context)
        processors: list[Processor] = [MissionTime(clock), RoundFloats(), _RENDER_JSON]
        self._log: Any = structlog.wrap_logger(
            _SinkLogger(sink),
            processors=processors,
            wrapper_class=structlog.BoundLogger,
            context_class=dict,
            cache_logger_on_first_use=False,
        ).bind(**self._context)

    @staticmethod
    def in_memory(**context: Any) -> Trace[MemorySink]:
        """A trace kept in a :class:`MemorySink`: read it back as ``trace.sink.events``
        (dicts) or ``trace.sink.lines`` (the JSON lines)."""
        return Trace(MemorySink(), **context)

    def bind(self, **context: Any) -> Trace[SinkT]:
        """A trace to the same sink with more context on every event."""
        return Trace(self.sink, clock=self._clock, **{**self._context, **context})

    def with_clock(self, clock: Callable[[], float]) -> Trace[SinkT]:
        """A trace to the same sink stamping ``t`` from ``clock``."""
        return Trace(self.sink, clock=clock, **self._context)

    def event(self, name: str, /, **fields: Any) -> None:
        """Write one event ``name`` with ``fields`` (and ``t``, and the bound context).

        The executive's event sink method: ``name`` is positional-only, so any field name
        (even ``name``) may be a field.
        """
        self._log.info(name, **fields)


def read_trace(path: str | Path) -> list[dict[str, Any]]:
    """Parse a trace file back into its events."""
    with Path(path).open(encoding="utf-8") as file:
        return [json.loads(line) for line in file if line.strip()]
