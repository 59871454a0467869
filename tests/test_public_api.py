"""The public face: ``pacexec.__all__`` (and ``pacexec.testing.__all__``) is what users import.

Every public name is exported once, resolves, is defined in a private module and re-exported
(``from ._x import Name as Name``), and has a docstring; no private name or module leaks. A
user replaces the criteria or the planner with the public names alone.
"""

from __future__ import annotations

import ast
import asyncio
import importlib
import inspect
import itertools
import math
import re
import textwrap
import types
from collections.abc import AsyncIterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import pacexec
import pacexec.testing

pytest_plugins = ["pytester"]

PACKAGE = Path(pacexec.__file__).parent
# Plugins the inner pytest goes without (see test_testing.py).
NOT_NEEDED = [f"-pno:looptime_{name}" for name in ("plugin", "chronometers", "timeproxies")]
NOT_NEEDED.append("-pno:hypothesispytest")
INIT = ast.parse((PACKAGE / "__init__.py").read_text(encoding="utf-8"))
# What a user implements, and must be able to read about, method by method.
PROTOCOLS = (
    "Robot", "Planner", "PlanningEpisode", "ForecastingEpisode", "TraceSink", "Consistency",
    "Commitment",
)  # fmt: skip


def reexports(tree: ast.Module = INIT) -> list[tuple[str, str, str]]:
    """(module, name, alias) of every ``from ._x import name as alias`` in ``__init__.py``
    (``module`` relative to the package: ``_clock``, ``_edges.mission``)."""
    return [
        (node.module or "", alias.name, alias.asname or alias.name)
        for node in tree.body
        if isinstance(node, ast.ImportFrom) and node.level == 1
        for alias in node.names
    ]


def private_module(module: str) -> types.ModuleType:
    """The private module or layer package ``module`` (relative to pacexec) the root imports."""
    return importlib.import_module(f"pacexec.{module}")


def public_names(private: types.ModuleType) -> set[str]:
    """What a private module offers its importers: its ``__all__``, or for a layer package
    without one the names its ``__init__`` re-exports explicitly (``from .x import N as N``)."""
    if hasattr(private, "__all__"):
        return set(private.__all__)
    assert private.__file__ is not None
    assert Path(private.__file__).name == "__init__.py", f"{private.__name__} has no __all__"
    tree = ast.parse(Path(private.__file__).read_text(encoding="utf-8"))
    return {alias for _, name, alias in reexports(tree) if name == alias}


def home(private: types.ModuleType, name: str) -> types.ModuleType:
    """The module that defines ``name``, following a layer package's re-exports."""
    if private.__file__ is None or Path(private.__file__).name != "__init__.py":
        return private
    tree = ast.parse(Path(private.__file__).read_text(encoding="utf-8"))
    for module, imported, alias in reexports(tree):
        if alias == name:
            return home(importlib.import_module(f"{private.__name__}.{module}"), imported)
    return private


def attribute_docstring(module: types.ModuleType, name: str) -> str | None:
    """The string literal right after the assignment of ``name`` in ``module``'s source."""
    tree = ast.parse(inspect.getsource(module))
    body = tree.body
    for node, after in itertools.pairwise(body):
        targets = node.targets if isinstance(node, ast.Assign) else [getattr(node, "target", None)]
        if any(isinstance(t, ast.Name) and t.id == name for t in targets):
            if isinstance(after, ast.Expr) and isinstance(after.value, ast.Constant):
                return str(after.value.value)
            return None
    return None


def documented(obj: Any, module: types.ModuleType, name: str) -> bool:
    """Classes and functions (also wrapped ones) by their own ``__doc__``; data by an attribute
    docstring."""
    if inspect.isclass(obj):
        return bool(vars(obj).get("__doc__"))
    if inspect.isfunction(inspect.unwrap(obj)):
        return bool(obj.__doc__)
    return bool(attribute_docstring(module, name))


class TestAll:
    """``pacexec.__all__`` lists exactly the public names, each once."""

    def test_each_name_is_listed_once_in_the_files_order(self) -> None:
        names = pacexec.__all__

        assert len(names) == len(set(names))
        assert names == sorted(names, key=lambda n: (not n.isupper(), n))

    def test_each_name_resolves(self) -> None:
        for name in pacexec.__all__:
            assert getattr(pacexec, name) is not None, name

    def test_each_name_is_re_exported_once_from_a_private_module(self) -> None:
        imported = reexports()

        assert sorted(alias for _, _, alias in imported) == sorted(pacexec.__all__)
        for module, name, alias in imported:
            assert module.startswith("_"), module
            assert name == alias, f"{module}.{name} is renamed {alias}"
            private = private_module(module)
            assert name in public_names(private), f"{name} is not public in {module}"
            assert getattr(private, name) is getattr(pacexec, name)

    def test_classes_and_functions_are_defined_where_they_are_imported_from(self) -> None:
        """In the module the root imports them from, or (a layer package) in one of its own."""
        for module, name, _ in reexports():
            obj = getattr(pacexec, name)
            if inspect.isclass(obj) or inspect.isfunction(obj):
                where = f"pacexec.{module}"
                assert obj.__module__ == where or obj.__module__.startswith(f"{where}."), (
                    name,
                    obj.__module__,
                )
                assert obj.__module__ == home(private_module(module), name).__name__, name

    def test_every_public_attribute_is_listed(self) -> None:
        public = {
            name
            for name, value in vars(pacexec).items()
            if not name.startswith("_")
            and not isinstance(value, types.ModuleType)
            and name != "annotations"  # from __future__
        }

        assert public == set(pacexec.__all__)

    def test_no_private_name_or_module_leaks_through_a_star_import(self) -> None:
        namespace: dict[str, Any] = {}
        exec("from pacexec import *", namespace)
        namespace.pop("__builtins__")

        assert set(namespace) == set(pacexec.__all__)
        assert not [n for n in namespace if n.startswith("_")]
        assert not [n for n, v in namespace.items() if isinstance(v, types.ModuleType)]

    def test_everything_is_documented(self) -> None:
        undocumented = [
            name
            for module, name, _ in reexports()
            if not documented(getattr(pacexec, name), home(private_module(module), name), name)
        ]

        assert undocumented == []
        assert pacexec.__doc__

    def test_every_method_a_user_implements_is_documented(self) -> None:
        missing = [
            f"{protocol}.{name}"
            for protocol in PROTOCOLS
            for name, member in vars(getattr(pacexec, protocol)).items()
            if inspect.isfunction(member)
            and (not name.startswith("_") or name in {"__call__", "__aiter__", "__anext__"})
            and not member.__doc__
        ]

        assert missing == []


def literal_blocks(doc: str) -> list[str]:
    """The indented blocks that follow ``::`` in a docstring, dedented."""
    return [textwrap.dedent(block) for block in re.findall(r"::\n\n((?:    .*\n|\n)+)", doc)]


class TestTestingModule:
    """``pacexec.testing`` is public too: the pytest plugin and the scripted planner."""

    def test_the_examples_in_its_documentation_pass(self, pytester: pytest.Pytester) -> None:
        blocks = literal_blocks(pacexec.testing.__doc__ or "")
        for n, block in enumerate(blocks):
            pytester.makepyfile(**{f"test_doc_{n}": block})
        result = pytester.runpytest("--strict-markers", "-pno:cacheprovider", *NOT_NEEDED)

        assert len(blocks) == 2
        result.assert_outcomes(passed=4)

    def test_each_name_resolves_once_and_is_documented(self) -> None:
        names = pacexec.testing.__all__

        assert len(names) == len(set(names))
        for name in names:
            obj = getattr(pacexec.testing, name)
            home = inspect.getmodule(obj) or pacexec.testing
            assert documented(obj, home, name), name

    def test_the_scripted_planner_comes_from_a_private_module(self) -> None:
        assert pacexec.testing.ScriptedPlanner.__module__ == "pacexec._planning.scripted"
        assert isinstance(pacexec.testing.ScriptedPlanner([]), pacexec.Planner)


# -- replacing the seams with the public names alone --------------------------------------


class CountdownEpisode:
    """A user's planner episode: the FSS loses its nearest point every cycle."""

    def __init__(self, points: list[float], x_star: float) -> None:
        self.points = points
        self.x_star = x_star
        self.cycle = 0

    def __aiter__(self) -> AsyncIterator[pacexec.CycleReport]:
        return self

    async def __anext__(self) -> pacexec.CycleReport:
        if self.cycle > len(self.points):
            raise StopAsyncIteration
        await pacexec.charge(0.5)
        fss = tuple(self.points[self.cycle :])
        self.cycle += 1
        return pacexec.CycleReport(
            episode=1,
            cycle=self.cycle - 1,
            origin=0.0,
            fss=fss,
            p_star=fss[0] if fss else None,
            min_c_new=40.0 if fss else math.inf,
            c_fp_star=50.0,
            fp_star_first=self.x_star,
            c_exp_next=0.5,
            cycle_time=0.5,
            exhausted=not fss,
        )

    def robot_moved(self, position: float) -> None:
        pass

    async def aclose(self) -> None:
        pass


class CountdownPlanner:
    """A user's planner."""

    def episode(
        self, position: float, belief: pacexec.Belief, *, number: int = 1
    ) -> pacexec.PlanningEpisode:
        return CountdownEpisode([2.0, 4.0, 6.0], 10.0)


class TestSeams:
    """Criteria and planners plug in from outside pacexec."""

    def test_a_users_planner_and_criteria_run_a_mission_with_public_names_only(self) -> None:
        decided: list[str] = []

        def wait_for_two_cycles(view: pacexec.CycleView) -> pacexec.Verdict:
            decided.append(f"{view.report.cycle}")
            return pacexec.Verdict(view.report.cycle >= 2, "two-cycles")

        def hold_back(view: pacexec.CycleView) -> float | None:
            return min(view.target_min, 1.0)

        strategy = pacexec.Strategy("mine", hold_back, wait_for_two_cycles)
        world = pacexec.World()
        robot = pacexec.SimulatedRobot(world, true_width=0.9, rng=np.random.default_rng(1))
        planner = CountdownPlanner()
        assert isinstance(planner, pacexec.Planner)

        async def main() -> pacexec.MissionResult:
            trace = pacexec.Trace.in_memory()
            return await pacexec.Executive(world, robot, planner, strategy, trace=trace).run()

        result = pacexec.run(main())

        assert decided == ["0", "1", "2"]
        assert (result.strategy, result.outcome, result.route) == ("mine", "normal", "gate")
        assert [(c.cycle, c.target, c.case) for c in result.cycle_log] == [
            (0, 1.0, "two-cycles"),
            (1, 1.0, "two-cycles"),
            (2, None, "two-cycles"),
        ]

    @pytest.mark.parametrize("name", PROTOCOLS)
    def test_the_protocols_are_public(self, name: str) -> None:
        assert inspect.isclass(getattr(pacexec, name))

    def test_the_executive_runs_inside_an_already_running_loop(self) -> None:
        world = pacexec.World()
        planner = pacexec.testing.ScriptedPlanner(
            [[pacexec.testing.cycle_report(0, (), world.x_star, cycle_time=0.5)]]
        )

        async def application() -> tuple[pacexec.MissionResult, float]:
            robot = pacexec.SimulatedRobot(world, true_width=0.8, rng=np.random.default_rng(0))
            ticks = 0.0

            async def other_work() -> None:
                nonlocal ticks
                while True:
                    await asyncio.sleep(1.0)
                    ticks += 1

            async with asyncio.TaskGroup() as group:
                ticker = group.create_task(other_work())
                result = await pacexec.Executive(world, robot, planner, "parallel").run()
                ticker.cancel()
            return result, ticks

        result, ticks = pacexec.run(application())

        assert (result.outcome, result.mission_time, ticks) == ("normal", 33.5, 33.0)
