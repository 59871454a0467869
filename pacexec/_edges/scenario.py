"""Scenario files: YAML documents validated by pydantic models, errors that name the field.

A scenario is a world (docs/model.md's parameters, :class:`~pacexec.World`, with its defaults
and units), the true gate width of the simulated mission (or ``null``: sample it from the prior
with the seed), the seed, and settings of the planner, the executive and the default strategy
and clock. Every key is optional; unknown keys are errors. ``python -m pacexec schema`` prints
the JSON Schema.

Every problem becomes a :class:`~pacexec.ScenarioError` whose ``field`` is the dotted path of
the offending key (``world.v_max``) or empty for the whole document (YAML syntax errors say the
line and column; an empty or missing file says so), with a one-line message that says what was
expected. Everything is checked before a mission starts:

- YAML syntax, duplicate keys, keys that are lists or mappings, an empty document, a document
  that is not a mapping;
- size, before anything is built: at most :data:`MAX_DOCUMENT` characters, :data:`MAX_VALUES`
  values once YAML aliases are expanded (an alias bomb is refused in milliseconds) and
  :data:`MAX_DEPTH` levels of nesting; error lines quote at most the start of a long value;
- unknown keys, at every level;
- types, strictly: ``v_max: yes`` (a YAML boolean) or ``seed: "3"`` (a string) are wrong types,
  not numbers; an integer is a fine float; numbers are YAML 1.2's (``1e-4``, ``0o17``, ``+.5``),
  and forms YAML 1.1 reads as other numbers (``017``, ``1:30``, ``0b1``) are refused;
- ranges: speeds, lengths, widths and times positive (or non-negative) and finite,
  probabilities in their intervals, counts at least 1;
- consistency: ``x0 < x_star <= x_gate``; ``mu0`` or ``p_passable``, not both; a fault that
  hangs needs ``executive.call_timeout``;
- limits that keep a mission finite: no drive, observation, first planning cycle, deadline or
  injected delay may last longer than :data:`MAX_SECONDS`, and the planner's first refinement
  cycle may need at most ``MAX_EVALUATIONS`` evaluations (its real computation time);
- ``planner.data`` (by :func:`load_scenario` and :func:`parse_scenario`): the file must be a
  learned data set made for the scenario's ``n_grid`` and ``n_bins``.
"""

from __future__ import annotations

import io
import os
import re
import select
import stat
import sys
from collections.abc import Hashable
from pathlib import Path
from typing import Any, Literal, NoReturn, Self, TextIO

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator
from pydantic_core import PydanticCustomError

from .._errors import EXCERPT, DataSetError, ScenarioError, excerpt
from .._executive import DEFAULT_STRATEGY, Fallback, StrategyName
from .._model.world import MAX_SECONDS, World
from .._planning.settings import MAX_EVALUATIONS, PlannerSettings
from .._robot.faults import FaultPlan

__all__ = [
    "MAX_SECONDS",
    "ExecutiveSettings",
    "PlannerSettings",
    "Scenario",
    "load_scenario",
    "parse_scenario",
    "scenario_schema",
]


class ExecutiveSettings(BaseModel):
    """How the executive talks to the robot."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    call_timeout: float | None = Field(
        default=5.0,
        gt=0.0,
        le=MAX_SECONDS,
        description="deadline of each robot call [s] (arrival and observing get their expected "
        "duration on top); null: no deadline",
    )
    max_episodes: int = Field(default=1000, ge=1, description="planning episodes before giving up")
    observe_retries: int = Field(
        default=2,
        ge=0,
        le=100,
        description="observations tried again at the same place after one failed or timed out",
    )
    observe_fallback: Fallback = Field(
        default="feasible",
        description="when every try failed before x*: feasible: drive to x* and observe there "
        "(the feasible plan); stop: stop the robot (a fault)",
    )


class Scenario(BaseModel):
    """One simulated mission: the world, the truth, the seed, and how to run it."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    description: str = Field(default="", description="what the scenario shows")
    world: World = Field(
        default_factory=lambda: World.model_validate({}),
        description="the gate world (docs/model.md §1)",
    )
    true_width: float | None = Field(
        default=None,
        gt=0.0,
        description="true gate width [m]; null: sampled from the prior with the seed",
    )
    seed: int = Field(default=0, ge=0, description="seed of the mission's random numbers")
    strategy: StrategyName = Field(
        default=DEFAULT_STRATEGY, description="default strategy of the CLI"
    )
    clock: Literal["virtual", "wall"] = Field(
        default="virtual", description="default clock of the CLI"
    )
    planner: PlannerSettings = Field(default_factory=PlannerSettings)
    executive: ExecutiveSettings = Field(default_factory=ExecutiveSettings)
    faults: FaultPlan = Field(
        default_factory=FaultPlan,
        description="faults to inject into the simulated robot and its observer (see FaultPlan)",
    )

    @model_validator(mode="after")
    def _check_limits(self) -> Self:
        problems = _limit_problems(self)
        if problems:
            field, problem = problems[0]
            # The field travels in the error's context: _scenario_error names it.
            raise PydanticCustomError(_LIMIT, problem, {"field": field})
        return self

    def with_overrides(self, **changes: Any) -> Scenario:
        """This scenario with top-level ``changes``, validated again (ScenarioError if bad)."""
        document = self.model_dump(mode="python", exclude_unset=False)
        document.update({k: v for k, v in changes.items() if v is not None})
        return _validate(document, source=None)

    def with_p_passable(self, p: float) -> Scenario:
        """This scenario with the prior given by ``p_passable = p`` (any ``mu0`` dropped)."""
        world = self.world.model_dump()
        world.update(p_passable=p, mu0=None)
        return self.with_overrides(world=world)

    def random_streams(self, seed: int | None = None) -> tuple[float, bool, np.random.Generator]:
        """The mission's true width, whether it was sampled, and the noise generator.

        Two independent streams are spawned from ``seed`` (default: the scenario's): one draws
        the width from the prior when the scenario gives none, the other the observation noise,
        so giving the width does not change the noise a seed produces.
        """
        width_seq, noise_seq = np.random.SeedSequence(self.seed if seed is None else seed).spawn(2)
        noise = np.random.default_rng(noise_seq)
        if self.true_width is not None:
            return self.true_width, False, noise
        prior = self.world.prior
        width = float(np.random.default_rng(width_seq).normal(prior.mu, prior.sigma))
        return width, True, noise

    @classmethod
    def from_yaml(cls, text: str, *, source: str | None = None) -> Self:
        """Parse and validate a YAML document."""
        scenario = parse_scenario(text, source=source)
        assert isinstance(scenario, cls)
        return scenario


_LIMIT = "scenario_limit"


def _limit_problems(scenario: Scenario) -> list[tuple[str, str]]:
    """(field, problem) of every limit a validated scenario breaks; see :data:`MAX_SECONDS`."""
    world = scenario.world
    problems: list[tuple[str, str]] = []
    limit = f"expected at most {MAX_SECONDS:g} s"
    # The longest drive of a mission: to the gate, back to x0 and through the hallway, with
    # the way beyond the gate on top.
    path = 2.0 * (world.x_gate - world.x0) + world.l_detour + world.l_after
    drive = path / world.v_max
    if not drive <= MAX_SECONDS:
        problems.append(
            (
                "world",
                f"a drive of {path:.3g} m at v_max {world.v_max:g} m/s takes {drive:.3g} s; "
                f"{limit} (shorter distances or a higher v_max)",
            )
        )
    if not world.t_obs <= MAX_SECONDS:
        problems.append(("world.t_obs", f"{limit}, got {world.t_obs!r}"))
    problems.extend(_magnitude_problems(scenario))
    try:
        scenario.planner.check(world)
    except ValueError as exc:
        problems.append(("planner.n_grid", str(exc)))
    evaluations = scenario.planner.first_refinement()
    if evaluations > MAX_EVALUATIONS:
        problems.append(
            (
                "planner",
                f"n_bins {scenario.planner.n_bins} and n_grid {scenario.planner.n_grid} make a "
                f"first refinement cycle of K (n_grid (n_grid + 1) / 2 - 1) = {evaluations:.3g} "
                f"evaluations (at about 5 us each, {evaluations * 5e-6:.3g} s of real "
                "computation); expected at most "
                f"{MAX_EVALUATIONS:.3g} (fewer bins or grid points)",
            )
        )
    timeout = scenario.executive.call_timeout
    for i, rule in enumerate(scenario.faults.rules):
        if not rule.delay <= MAX_SECONDS:
            problems.append((f"faults.rules.{i}.delay", f"{limit}, got {rule.delay!r}"))
        if rule.effect == "hang" and timeout is None:
            problems.append(
                (
                    f"faults.rules.{i}.effect",
                    "a call that hangs needs a deadline; give executive.call_timeout (it is null)",
                )
            )
    return problems


#: The largest length or width [m] a scenario may give: the robot's answers (positions and
#: measured widths, this and noise) must stay below the executive's 1e12 (``MAX_MAGNITUDE``).
MAX_LENGTH = 1e11
#: The highest v_max [m/s]: at 1e200 the predictor's features of a drive's time are NaN (the
#: planner faults); 1e150 runs.
MAX_SPEED = 1e150


def _magnitude_problems(scenario: Scenario) -> list[tuple[str, str]]:
    """Values a run is certain to refuse later (a fault): refused up front instead."""
    world = scenario.world
    lengths = {
        "world.x0": world.x0,
        "world.x_star": world.x_star,
        "world.x_gate": world.x_gate,
        "world.l_after": world.l_after,
        "world.l_detour": world.l_detour,
        "world.robot_width": world.robot_width,
        "world.sigma0": world.sigma0,
        "world.mu0": world.mu0,
        "true_width": scenario.true_width,
    }
    problems = [
        (
            field,
            f"expected at most {MAX_LENGTH:g} m in size (the robot's answers must stay below "
            f"1e+12), got {value!r}",
        )
        for field, value in lengths.items()
        if value is not None and not abs(value) <= MAX_LENGTH
    ]
    if not world.v_max <= MAX_SPEED:
        problems.append(("world.v_max", f"expected at most {MAX_SPEED:g} m/s, got {world.v_max!r}"))
    return problems


def scenario_schema() -> dict[str, Any]:
    """The JSON Schema of a scenario document."""
    return Scenario.model_json_schema()


# -- YAML ----------------------------------------------------------------------------------


#: The longest scenario document read [characters]; the shipped ones are about 1,000.
MAX_DOCUMENT = 100_000
#: The most values (scalars, lists, mappings) a document may hold with its aliases expanded.
MAX_VALUES = 10_000
#: The deepest nesting of lists and mappings a document may have.
MAX_DEPTH = 20


class _TooBig(yaml.MarkedYAMLError):
    """A document beyond :data:`MAX_VALUES` or :data:`MAX_DEPTH` (refused before it is built)."""


_TOO_DEEP = f"nested deeper than {MAX_DEPTH} levels; expected at most {MAX_DEPTH}"
_TOO_MANY = (
    f"the document holds more than {MAX_VALUES:,} values once its aliases are expanded; "
    f"expected at most {MAX_VALUES:,}"
)


class _Loader(yaml.SafeLoader):
    """A safe loader that refuses duplicate keys (PyYAML silently keeps the last one).

    It stops at :data:`MAX_DEPTH` levels of nesting while composing: PyYAML's scanner takes
    time quadratic in the depth of ``[[[...`` (two seconds at 2,000 levels), and its composer
    recursion would end in a RecursionError.
    """

    _depth = 0

    def compose_node(self, parent: yaml.Node | None, index: int) -> yaml.Node | None:
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                mark = self.peek_event().start_mark  # type: ignore[no-untyped-call]
                raise _TooBig(None, None, _TOO_DEEP, mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


_MERGE_TAG = "tag:yaml.org,2002:merge"


def _mapping_without_duplicates(loader: _Loader, node: yaml.MappingNode) -> dict[Any, Any]:
    """A mapping whose own keys are distinct; merge keys (``<<: *base``) are merged first, so
    that its own keys override the merged ones, as YAML says."""
    seen: set[Any] = set()
    for key_node, _value in node.value:
        if key_node.tag == _MERGE_TAG:
            continue
        key = loader.construct_object(key_node, deep=True)
        if not isinstance(key, Hashable):
            raise yaml.constructor.ConstructorError(
                None, None, f"expected a name as a key, got a {type(key).__name__}",
                key_node.start_mark,
            )  # fmt: skip
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {excerpt(key)}", key_node.start_mark
            )
        seen.add(key)
    return loader.construct_mapping(node, deep=True)


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping_without_duplicates)

# Numbers are read as YAML 1.2 reads them (PyYAML reads YAML 1.1). The forms whose meaning
# differs between the two are refused rather than read one way: a leading zero (017: octal 15
# in 1.1, 17 in 1.2), base 60 (1:30: 90 in 1.1, a string in 1.2) and 0b1 (1 in 1.1, a string
# in 1.2). 1.2's own forms read as 1.2 says: 0o17 (15), 0x1f, +.5, 1e-4 (an exponent without
# a dot, a string in 1.1). Digit groups (1_000) stay numbers, as in 1.1. Booleans are 1.1's
# (yes, no, on, off too): no field takes a boolean, so every one is refused as a wrong type.
_INT_TAG = "tag:yaml.org,2002:int"
_FLOAT_TAG = "tag:yaml.org,2002:float"
_AMBIGUOUS_TAG = "tag:pacexec,2026:ambiguous-number"
_Loader.yaml_implicit_resolvers = {
    first: [(tag, regexp) for tag, regexp in resolvers if tag not in (_INT_TAG, _FLOAT_TAG)]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_NUMBER_START = list("-+0123456789.")
_Loader.add_implicit_resolver(
    _AMBIGUOUS_TAG,
    re.compile(
        r"^(?:[-+]?0[0-9_]+|[-+]?0b[0-1_]+|[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+(?:\.[0-9_]*)?)$"
    ),
    _NUMBER_START,
)
_Loader.add_implicit_resolver(
    _INT_TAG,
    re.compile(r"^(?:[-+]?(?:0|[1-9][0-9_]*)|[-+]?0o[0-7_]+|[-+]?0x[0-9a-fA-F_]+)$"),
    _NUMBER_START,
)
_Loader.add_implicit_resolver(
    _FLOAT_TAG,
    re.compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*\.[0-9_]*|\.[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)?
        |[-+]?[0-9][0-9_]*[eE][-+]?[0-9]+
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
        re.VERBOSE,
    ),
    _NUMBER_START,
)


def _ambiguous_number(loader: _Loader, node: yaml.ScalarNode) -> NoReturn:
    value = loader.construct_scalar(node)
    raise yaml.constructor.ConstructorError(
        None, None,
        f"{value!r} means one number in YAML 1.1 and another (or a string) in YAML 1.2, which "
        "scenarios follow; write it plainly (17 rather than 017, 0o17 for octal, 90 rather "
        "than 1:30, 1 rather than 0b1), or quote a string",
        node.start_mark,
    )  # fmt: skip


def _octal_int(loader: _Loader, node: yaml.ScalarNode) -> int:
    """An int, with 1.2's 0o17 (PyYAML's 1.1 constructor reads 0o17 only by luck of int())."""
    value = str(loader.construct_scalar(node)).replace("_", "")
    sign = -1 if value.startswith("-") else 1
    digits = value.lstrip("-+")
    if digits.startswith("0o"):
        return sign * int(digits[2:], 8)
    return int(loader.construct_yaml_int(node))


_Loader.add_constructor(_AMBIGUOUS_TAG, _ambiguous_number)
_Loader.add_constructor(_INT_TAG, _octal_int)


def _load_yaml(text: str) -> Any:
    """``yaml.load`` with :class:`_Loader`, refusing a document too big once aliases expand.

    The node graph is measured before any Python object is built: an alias bomb (nine levels
    of nine aliases is 471 bytes and 10^9 values) costs what its nodes cost, not its expansion.
    """
    loader = _Loader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _measure(node, 1, {}, set())
        return loader.construct_document(node)
    finally:
        loader.dispose()


def _measure(node: yaml.Node, depth: int, sizes: dict[int, tuple[int, int]], path: set[int]) -> int:
    """The values under ``node`` (itself included), with aliases expanded; raises _TooBig.

    ``sizes`` memoises (values, height) by node, so shared nodes are measured once; ``path``
    holds the nodes above, so a recursive alias counts nothing here (the constructor says it).
    """
    key = id(node)
    if key in path:
        return 0
    if key not in sizes:
        if depth > MAX_DEPTH:
            raise _TooBig(None, None, _TOO_DEEP, node.start_mark)
        children: list[yaml.Node] = []
        if isinstance(node, yaml.SequenceNode):
            children = node.value
        elif isinstance(node, yaml.MappingNode):
            children = [part for pair in node.value for part in pair]
        path.add(key)
        values, height = 1, 0
        for child in children:
            values += _measure(child, depth + 1, sizes, path)
            height = max(height, sizes.get(id(child), (0, 0))[1])
            if values > MAX_VALUES:
                raise _TooBig(None, None, _TOO_MANY, node.start_mark)
        path.discard(key)
        sizes[key] = (values, height + 1)
    values, height = sizes[key]
    if depth + height - 1 > MAX_DEPTH:  # a shared node met deeper than where it was measured
        raise _TooBig(None, None, _TOO_DEEP, node.start_mark)
    return values


def parse_scenario(text: str, *, source: str | None = None, folder: Path | None = None) -> Scenario:
    """Parse and validate a YAML scenario document; ScenarioError names what is wrong.

    ``folder`` is the scenario file's: a relative ``planner.data`` that the working directory
    does not hold is looked up there (:func:`load_scenario` passes it).
    """
    if len(text) > MAX_DOCUMENT:
        raise ScenarioError(
            "", f"{len(text):,} characters; expected at most {MAX_DOCUMENT:,}", source=source
        )
    try:
        document = _load_yaml(text)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        problem = exc.problem or exc.context or "invalid YAML"
        raise ScenarioError("", f"{where}{problem}", source=source) from None
    except yaml.reader.ReaderError as exc:
        what = f"#x{exc.character:04x}" if isinstance(exc.character, int) else repr(exc.character)
        problem = f"character {exc.position + 1}: unacceptable character {what}: {exc.reason}"
        raise ScenarioError("", problem, source=source) from None
    except yaml.YAMLError as exc:
        raise ScenarioError("", f"invalid YAML: {exc}", source=source) from None
    if document is None:
        raise ScenarioError(
            "", "the document is empty; expected a mapping such as 'world: {...}'", source=source
        )
    if not isinstance(document, dict):
        raise ScenarioError(
            "", f"expected a mapping at the top level, got {type(document).__name__}", source=source
        )
    if folder is not None:
        _data_beside(document, folder)
    scenario = _validate(document, source=source, strict=True)
    _check_data(scenario, source)
    return scenario


def _data_beside(document: dict[str, Any], folder: Path) -> None:
    """A relative ``planner.data`` missing from the working directory, found beside the file.

    The working directory comes first, so that a scenario that ran before reads the same file.
    """
    planner = document.get("planner")
    data = planner.get("data") if isinstance(planner, dict) else None
    if not isinstance(data, str) or not data or Path(data).is_absolute() or Path(data).exists():
        return
    beside = folder / data
    if beside.exists():
        assert isinstance(planner, dict)
        planner["data"] = str(beside)


def load_scenario(path: str | Path, *, notices: TextIO | None = None) -> Scenario:
    """Read and validate a scenario file.

    At most :data:`MAX_DOCUMENT` characters (and one more, to know) are read, whatever the
    file: ``/dev/zero`` or a huge file is refused after 100 kB, not read to the end. A named
    pipe with no writer yet is said on ``notices`` (default stderr) before the wait for one.
    """
    source = str(path)
    try:
        text = _read_bounded(Path(path), notices)
    except FileNotFoundError:
        raise ScenarioError("", "no such file", source=source) from None
    except IsADirectoryError:
        raise ScenarioError("", "is a directory, expected a YAML file", source=source) from None
    except UnicodeDecodeError as exc:
        raise ScenarioError("", f"not UTF-8 text ({exc.reason})", source=source) from None
    except OSError as exc:
        raise ScenarioError("", f"cannot read: {exc.strerror}", source=source) from None
    if len(text) > MAX_DOCUMENT:
        raise ScenarioError(
            "", f"more than {MAX_DOCUMENT:,} characters; expected at most {MAX_DOCUMENT:,}",
            source=source,
        )  # fmt: skip
    return parse_scenario(text, source=source, folder=Path(path).parent)


#: The bytes that surely hold more than :data:`MAX_DOCUMENT` characters (UTF-8: 1-4 a character).
_MAX_BYTES = 4 * (MAX_DOCUMENT + 1)


def _read_bounded(path: Path, notices: TextIO | None) -> str:
    """The text of ``path``, or more than :data:`MAX_DOCUMENT` characters of it."""
    if stat.S_ISFIFO(path.stat().st_mode):
        data = _read_pipe(path, notices)
    else:
        with path.open("rb") as handle:
            data = handle.read(_MAX_BYTES)
    if len(data) >= _MAX_BYTES:
        return "x" * (MAX_DOCUMENT + 1)  # too long: what it holds is never looked at
    # What Path.read_text does (universal newlines), from the bytes read.
    return io.TextIOWrapper(io.BytesIO(data), encoding="utf-8").read()


def _read_pipe(path: Path, notices: TextIO | None) -> bytes:
    """Up to ``_MAX_BYTES`` of a named pipe; one with no writer yet is said, then awaited.

    Opened without blocking, a pipe reads end-of-file when it has no writer, and raises
    BlockingIOError when it has one that has not written yet. The descriptor stays open while
    waiting, so a writer that comes, writes and goes cannot lose its data.
    """
    descriptor = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    try:
        try:
            first = os.read(descriptor, _MAX_BYTES)
        except BlockingIOError:
            first = None  # a writer, no data yet
        if first == b"":
            print(
                f"pacexec: {path} is a pipe with no writer yet; waiting for one (Ctrl-C to stop)",
                file=notices or sys.stderr,
                flush=True,
            )
            # Readable once a writer has written or come and gone; Ctrl-C interrupts the wait.
            select.select([descriptor], [], [])
            first = os.read(descriptor, _MAX_BYTES)
        os.set_blocking(descriptor, True)
        chunks = [first or b""]
        size = len(chunks[0])
        while size < _MAX_BYTES and (chunk := os.read(descriptor, _MAX_BYTES - size)):
            chunks.append(chunk)
            size += len(chunk)
        return b"".join(chunks)
    finally:
        os.close(descriptor)


def _validate(document: dict[str, Any], *, source: str | None, strict: bool = False) -> Scenario:
    """Validate; ``strict`` for documents a person wrote (no "3" for 3, no yes for 1.0)."""
    try:
        return Scenario.model_validate(document, strict=strict)
    except ValidationError as exc:
        raise _scenario_error(exc, source) from None


#: The planner settings a learned data set must share with the scenario that uses it.
DATA_PARAMETERS = ("n_grid", "n_bins")


def _check_data(scenario: Scenario, source: str | None) -> None:
    """``planner.data`` must be a readable data set learned for the scenario's parameters."""
    path = scenario.planner.data
    if path is None:
        return
    from .._planning.predictor import DataSet  # noqa: PLC0415 (heavy: scipy)

    try:
        data = DataSet.load(path)
    except DataSetError as exc:
        raise ScenarioError("planner.data", str(exc), source=source) from None
    planner = scenario.planner.model_dump()
    differ = [k for k in DATA_PARAMETERS if data.params.get(k) != planner[k]]
    if differ:
        learned = ", ".join(f"{k}={data.params.get(k)!r}" for k in differ)
        wanted = ", ".join(f"{k}={planner[k]!r}" for k in differ)
        raise ScenarioError(
            "planner.data",
            f"{path} was learned with {learned}, but the scenario's planner has {wanted}; "
            "expected a data set learned for the scenario's parameters (or null: the shipped one)",
            source=source,
        )


def _scenario_error(exc: ValidationError, source: str | None) -> ScenarioError:
    """The first error of ``exc`` as a one-line ScenarioError (the count of the others)."""
    errors = exc.errors(include_url=False)
    first = errors[0]
    path = ".".join(
        str(part) if len(str(part)) <= EXCERPT else excerpt(part) for part in first["loc"]
    )
    kind = first["type"]
    if kind == _LIMIT:
        path = str(first.get("ctx", {}).get("field", path))
    if kind == "extra_forbidden":
        model = _model_at(first["loc"][:-1])
        known = ", ".join(model.model_fields) if model is not None else ""
        problem = "unknown key" + (f"; expected one of {known}" if known else "")
    else:
        problem = str(first["msg"]).removeprefix("Value error, ")
        if kind not in {"value_error", "missing", _LIMIT} and "input" in first:
            problem += f", got {excerpt(first['input'])}"
    if len(errors) > 1:
        problem += f" (and {len(errors) - 1} more problem{'s' if len(errors) > 2 else ''})"
    return ScenarioError(path, problem, source=source)


def _model_at(loc: tuple[int | str, ...]) -> type[BaseModel] | None:
    model: type[BaseModel] = Scenario
    for part in loc:
        info = model.model_fields.get(str(part))
        annotation = info.annotation if info is not None else None
        if not (isinstance(annotation, type) and issubclass(annotation, BaseModel)):
            return None
        model = annotation
    return model
