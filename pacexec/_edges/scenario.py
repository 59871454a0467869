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

import copy
from pathlib import Path
from typing import Any, Literal, Self, TextIO

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator
from pydantic_core import PydanticCustomError

from .._errors import EXCERPT, DataSetError, ScenarioError, excerpt
from .._executive import DEFAULT_STRATEGY, ConsistencyName, Fallback, StrategyName
from .._model.belief import Belief
from .._model.map2d import MapWorld
from .._model.world import MAX_SECONDS, World
from .._planning.settings import MAX_EVALUATIONS, PlannerSettings
from .._robot.faults import FaultPlan
from .scenario2d import map_world
from .scenario_text import MAX_DOCUMENT, load_yaml, read_bounded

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


RobotKind = Literal["ideal", "irsim"]
"""Which simulated robot drives a map: the ideal :class:`~pacexec.MapRobot` or IR-SIM's
(:class:`~pacexec.IRSimRobot`, the ``sim`` extra)."""


class Scenario(BaseModel):
    """One simulated mission: the world, the truth, the seed, and how to run it."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    description: str = Field(default="", description="what the scenario shows")
    world: World = Field(
        default_factory=lambda: World.model_validate({}),
        description="the gate world (docs/model.md §1)",
    )
    world2d: dict[str, Any] | None = Field(
        default=None,
        description="a 2-D map instead of the corridor (docs/model.md §8): its fields, and "
        "detour_now; give world or world2d, not both",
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
    robot: RobotKind = Field(
        default="ideal",
        description="default simulated robot of the CLI: the ideal one, or on a world2d: map "
        "irsim, IR-SIM's differential drive (needs pacexec[sim])",
    )
    consistency: ConsistencyName | None = Field(
        default=None,
        description="where the robot heads while it plans, in every strategy that heads by "
        "the FSS (parallel, oracle and the hiding family): strict, expected-gain, clusters or "
        "stand (pacexec.with_consistency); default: each strategy's own (expected-gain for "
        "the hiding family, strict for parallel and oracle)",
    )
    planner: PlannerSettings = Field(default_factory=PlannerSettings)
    executive: ExecutiveSettings = Field(default_factory=ExecutiveSettings)
    faults: FaultPlan = Field(
        default_factory=FaultPlan,
        description="faults to inject into the simulated robot and its observer (see FaultPlan)",
    )

    @model_validator(mode="after")
    def _one_world(self) -> Self:
        # (compared with the default, not by the fields set: with_overrides sets them all)
        if self.world2d is not None and self.world != World.model_validate({}):
            raise ValueError("give world (the corridor) or world2d (a map), not both")
        if self.robot != "ideal" and self.world2d is None:
            problem = f"{self.robot!r} drives a map only (world2d:); the corridor's robot is ideal"
            raise PydanticCustomError(_LIMIT, problem, {"field": "robot"})
        return self

    @property
    def map_world(self) -> MapWorld | None:
        """The world of ``world2d:`` (built once per map), or None on the corridor."""
        if self.world2d is None:
            return None
        return map_world(self.world2d, self.planner.spacing)

    @property
    def prior(self) -> Belief:
        """The belief about the gate's width before any look, in the scenario's world."""
        world = self.map_world
        return self.world.prior if world is None else world.prior

    @property
    def robot_width(self) -> float:
        """The robot's width W in the scenario's world [m]: a gate wider than it is passable."""
        world = self.map_world
        return self.world.robot_width if world is None else world.robot_width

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
        """This scenario with the prior given by ``p_passable = p`` (any ``mu0`` dropped); on
        a map, the prior of the gate it plans for (the first)."""
        if self.world2d is not None:
            section = copy.deepcopy(self.world2d)
            gate = section["gates"][0]
            gate.pop("mu0", None)
            gate["p_passable"] = p
            return self.with_overrides(world2d=section)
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
        prior = self.prior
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
        document = load_yaml(text)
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
    _check_map(scenario, source)
    return scenario


def _check_map(scenario: Scenario, source: str | None) -> None:
    """A ``world2d:`` section must build into a map a mission can plan on."""
    try:
        scenario.map_world  # noqa: B018 - building it is the check
    except ScenarioError as exc:
        raise ScenarioError(exc.field, exc.problem, source=source) from None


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
        text = read_bounded(Path(path), notices)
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


def _validate(document: dict[str, Any], *, source: str | None, strict: bool = False) -> Scenario:
    """Validate; ``strict`` for documents a person wrote (no "3" for 3, no yes for 1.0)."""
    try:
        return Scenario.model_validate(document, strict=strict)
    except ValidationError as exc:
        raise _scenario_error(exc, source) from None


#: The planner settings a learned data set must share with the scenario that uses it.
DATA_PARAMETERS = ("n_grid", "n_bins")
#: The same on a map, where the lattice replaces the grid (``pacexec learn SCENARIO ...``).
MAP_DATA_PARAMETERS = ("n_bins",)


def _check_data(scenario: Scenario, source: str | None) -> None:
    """``planner.data`` must be a readable data set learned for the scenario's parameters (on
    a map: learned on the corridor's grid or on maps, with the scenario's n_bins; on the
    corridor: not learned on maps)."""
    path = scenario.planner.data
    if path is None:
        return
    from .._planning.predictor import DataSet  # noqa: PLC0415 (heavy: scipy)

    try:
        data = DataSet.load(path)
    except DataSetError as exc:
        raise ScenarioError("planner.data", str(exc), source=source) from None
    on_maps = data.params.get("world") == "map2d"
    if on_maps and scenario.world2d is None:
        raise ScenarioError(
            "planner.data",
            f"{path} was learned on 2-D maps; expected a data set learned on the corridor "
            "(`pacexec learn` without a scenario), or null: the shipped one",
            source=source,
        )
    planner = scenario.planner.model_dump()
    keys = MAP_DATA_PARAMETERS if scenario.world2d is not None else DATA_PARAMETERS
    differ = [k for k in keys if data.params.get(k) != planner[k]]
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
