"""Every exception pacexec raises on purpose, in one place.

The hierarchy::

    PacexecError                      base of everything below
    ├── ClockError                    the event loop cannot go on
    │   ├── DeadlockError             nobody can wake: nothing ready, no timer, no outside work;
    │   │                             or outside work holding time for hold_timeout, silent
    │   ├── LivelockError             too many loop iterations without time advancing
    │   └── UnsupportedOnVirtualClock real I/O (sockets, subprocesses, signals) on the virtual clock
    ├── ScenarioError (ValueError)    a scenario file or value is wrong; names the field
    ├── DataSetError (ValueError)     a learned data set is missing, corrupt or for other parameters
    ├── MissionError                  a mission could not finish normally
    │   ├── MotionError               the motion controller raised or did not answer in time
    │   ├── ObservationError          observing failed or timed out after every retry
    │   └── PlannerError              the planner raised
    └── InjectedFault (RuntimeError)  a fault injected on purpose (FaultyRobot, scenario faults:)

Messages say what was expected and what came instead.
"""

from __future__ import annotations

__all__ = [
    "EXCERPT",
    "ClockError",
    "DataSetError",
    "DeadlockError",
    "InjectedFault",
    "LivelockError",
    "MissionError",
    "MotionError",
    "ObservationError",
    "PacexecError",
    "PlannerError",
    "ScenarioError",
    "UnsupportedOnVirtualClock",
    "excerpt",
]

#: The characters of an offending value an error message echoes (:func:`excerpt`).
EXCERPT = 60
#: The longest line a :class:`ScenarioError` prints; the middle of a longer one is cut.
MAX_LINE = 1000


def excerpt(value: object, limit: int = EXCERPT) -> str:
    """``repr(value)``, or its first ``limit`` characters and its length if it is longer."""
    text = repr(value)
    if len(text) <= limit:
        return text
    return f"{text[:limit]}... ({len(text):,} characters)"


class PacexecError(Exception):
    """Base class of every error pacexec raises on purpose."""


class ClockError(PacexecError, RuntimeError):
    """The event loop cannot go on."""


class DeadlockError(ClockError):
    """Nothing is ready, no timer is pending and no outside work is outstanding.

    On a wall clock the program would hang for ever; the virtual clock says so at once. The
    message names every waiting task and the line where it awaits. Also raised when outside
    work holds time still without calling back for the loop's ``hold_timeout`` (real seconds):
    it waits on something the loop cannot give (a job waiting on the loop after handing it a
    callback lets time move instead); the message names each hold and where it waits.
    """


class LivelockError(ClockError):
    """The loop ran more iterations than allowed without time advancing."""


class UnsupportedOnVirtualClock(ClockError, NotImplementedError):  # noqa: N818
    """Real I/O (sockets, subprocesses, signal handlers) was asked of the virtual clock."""


class ScenarioError(PacexecError, ValueError):
    """A scenario document or value is wrong.

    ``field`` is the dotted path of the offending field (empty for the whole document) and
    ``problem`` says what was expected; ``str(error)`` is a one-line message for a user (line
    breaks in a key or a value are written ``\\n``).
    """

    def __init__(self, field: str, problem: str, *, source: str | None = None) -> None:
        self.field = field
        self.problem = problem
        self.source = source
        where = f"{source}: " if source else ""
        what = f"{field}: " if field else ""
        # One line, whatever a key or a value held, and a short one.
        line = f"{where}{what}{problem}".replace("\r", "\\r").replace("\n", "\\n")
        if len(line) > MAX_LINE:
            half = MAX_LINE // 2
            line = f"{line[:half]} ... ({len(line) - 2 * half:,} characters cut) ... {line[-half:]}"
        super().__init__(line)


class DataSetError(PacexecError, ValueError):
    """A learned data set is missing, corrupt, or was made for other parameters."""


class MissionError(PacexecError):
    """A mission could not finish normally; ``cause`` says why."""


class MotionError(MissionError):
    """The motion controller raised, or did not answer within its deadline."""


class ObservationError(MissionError):
    """Observing failed or timed out after every retry."""


class PlannerError(MissionError):
    """The planner raised while refining."""


class InjectedFault(PacexecError, RuntimeError):  # noqa: N818 (a fault, not an error)
    """A fault a :class:`~pacexec.FaultPlan` injected on purpose (``effect: raise``).

    The executive treats it as any other exception of a robot call: it becomes a
    :class:`MotionError` or an :class:`ObservationError` naming it.
    """
