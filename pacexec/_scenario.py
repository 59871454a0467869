"""Scenario files: YAML documents validated by pydantic models, errors that name the field.

A scenario is a world (the model page's parameters, :class:`~pacexec.World`, with its defaults
and units), the true gate width of the simulated mission (or ``null``: sample it from the prior
with the seed), the seed, and settings of the planner, the executive and the default strategy
and clock. Every key is optional; unknown keys are errors. ``python -m pacexec schema`` prints
the JSON Schema.

Every problem becomes a :class:`~pacexec.ScenarioError` whose ``field`` is the dotted path of
the offending key (``world.v_max``) or empty for the whole document (YAML syntax errors say the
line and column; an empty or missing file says so).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal, Self

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from ._errors import ScenarioError
from ._world import World

__all__ = [
    "ExecutiveSettings",
    "PlannerSettings",
    "Scenario",
    "load_scenario",
    "parse_scenario",
    "scenario_schema",
]

StrategyName = Literal["parallel", "sequential", "oracle", "naive"]


class PlannerSettings(BaseModel):
    """How the anytime planner charges its compute time."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    timing: Literal["modelled", "measured", "none"] = Field(
        default="modelled",
        description="modelled: tau per evaluation (deterministic); measured: CPU time x factor; "
        "none: planning takes no time",
    )
    factor: float = Field(default=1.0, gt=0.0, description="slowdown factor of measured timing")
    data: str | None = Field(
        default=None,
        description="learned data set of the improvement predictor (a file made by `pacexec "
        "learn`, relative to the working directory); null: the one shipped with pacexec",
    )
    min_reach: float = Field(
        default=1e-6,
        ge=0.0,
        lt=1.0,
        description="open nodes reached with a lower probability are pruned",
    )


class ExecutiveSettings(BaseModel):
    """How the executive talks to the robot."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    call_timeout: float | None = Field(
        default=5.0,
        gt=0.0,
        description="deadline of each robot call [s] (arrival and observing get their expected "
        "duration on top); null: no deadline",
    )
    max_episodes: int = Field(default=1000, ge=1, description="planning episodes before giving up")


class Scenario(BaseModel):
    """One simulated mission: the world, the truth, the seed, and how to run it."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    description: str = Field(default="", description="what the scenario shows")
    world: World = Field(
        default_factory=lambda: World.model_validate({}),
        description="the gate world (model page §1)",
    )
    true_width: float | None = Field(
        default=None,
        gt=0.0,
        description="true gate width [m]; null: sampled from the prior with the seed",
    )
    seed: int = Field(default=0, ge=0, description="seed of the mission's random numbers")
    strategy: StrategyName = Field(default="parallel", description="default strategy of the CLI")
    clock: Literal["virtual", "wall"] = Field(
        default="virtual", description="default clock of the CLI"
    )
    planner: PlannerSettings = Field(default_factory=PlannerSettings)
    executive: ExecutiveSettings = Field(default_factory=ExecutiveSettings)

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


def scenario_schema() -> dict[str, Any]:
    """The JSON Schema of a scenario document."""
    return Scenario.model_json_schema()


# -- YAML ----------------------------------------------------------------------------------


class _Loader(yaml.SafeLoader):
    """A safe loader that refuses duplicate keys (PyYAML silently keeps the last one)."""


def _mapping_without_duplicates(loader: _Loader, node: yaml.MappingNode) -> dict[Any, Any]:
    seen: set[Any] = set()
    for key_node, _value in node.value:
        key = loader.construct_object(key_node, deep=True)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", key_node.start_mark
            )
        seen.add(key)
    return loader.construct_mapping(node, deep=True)


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping_without_duplicates)


def parse_scenario(text: str, *, source: str | None = None) -> Scenario:
    """Parse and validate a YAML scenario document; ScenarioError names what is wrong."""
    try:
        document = yaml.load(text, Loader=_Loader)  # a SafeLoader subclass
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        problem = exc.problem or exc.context or "invalid YAML"
        raise ScenarioError("", f"{where}{problem}", source=source) from None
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
    return _validate(document, source=source)


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file."""
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError("", "no such file", source=source) from None
    except IsADirectoryError:
        raise ScenarioError("", "is a directory, expected a YAML file", source=source) from None
    except UnicodeDecodeError as exc:
        raise ScenarioError("", f"not UTF-8 text ({exc.reason})", source=source) from None
    except OSError as exc:
        raise ScenarioError("", f"cannot read: {exc.strerror}", source=source) from None
    return parse_scenario(text, source=source)


def _validate(document: dict[str, Any], *, source: str | None) -> Scenario:
    try:
        return Scenario.model_validate(document)
    except ValidationError as exc:
        raise _scenario_error(exc, source) from None


def _scenario_error(exc: ValidationError, source: str | None) -> ScenarioError:
    """The first error of ``exc`` as a one-line ScenarioError (the count of the others)."""
    errors = exc.errors(include_url=False)
    first = errors[0]
    path = ".".join(str(part) for part in first["loc"])
    kind = first["type"]
    if kind == "extra_forbidden":
        model = _model_at(first["loc"][:-1])
        known = ", ".join(model.model_fields) if model is not None else ""
        problem = "unknown key" + (f"; expected one of {known}" if known else "")
    else:
        problem = str(first["msg"]).removeprefix("Value error, ")
        if kind not in {"value_error", "missing"} and "input" in first:
            problem += f", got {first['input']!r}"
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
