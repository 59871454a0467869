"""Generated scenario documents, valid and broken: each runs or fails in one line; none crashes.

Documents are mutations of valid ones (the files in ``scenarios/`` and a few more): a value
replaced by one of another type or out of its range, a key deleted or added, a section replaced,
characters inserted or cut, or garbage text. Each is fed to the loader and to the command line
(in-process, and a few through ``python -m pacexec``, always on the virtual clock). Either the
mission runs (exit 0, or 1 for a mission that ended in a fault, with a summary and no traceback)
or the scenario is refused before it starts (exit 2, one line on stderr, nothing on stdout).

Counts are drawn small (or absurdly large): a valid ``n_grid`` of thousands makes a planner
that is slow, not wrong, and this test is about input, not about the planner's complexity. A
slow example fails through hypothesis's deadline.
"""

from __future__ import annotations

import contextlib
import copy
import io
import os
import re
import subprocess
import sys
import tempfile
from datetime import timedelta
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from pacexec import ScenarioError, parse_scenario
from pacexec._edges.cli import main

pytestmark = pytest.mark.slow  # a few seconds each (subprocesses, missions): scheduled first

ROOT = Path(__file__).resolve().parents[2]
FILES = sorted((ROOT / "scenarios").glob("*.yaml"))
TINY = yaml.safe_load((ROOT / "scenarios" / "tiny.yaml").read_text())
BASES: list[dict[str, Any]] = [
    *(yaml.safe_load(path.read_text()) for path in FILES),
    {},
    {**TINY, "strategy": "sequential", "executive": {"call_timeout": 0.5, "observe_retries": 1}},
    {
        **TINY,
        "strategy": "naive",
        "faults": {
            "seed": 3,
            "rules": [
                {"call": "observe", "nth": 1, "times": 2},
                {"call": "move_to", "probability": 0.2, "effect": "delay", "delay": 0.1},
            ],
        },
    },
    {**TINY, "world": {**TINY["world"], "mu0": 0.75, "p_passable": None}, "true_width": None},
]
WARNING = re.compile(r"^\S+\.py:\d+: \w*Warning: ")
WORDS = ["parallel", "oracle", "wall", "virtual", "none", "measured", "observe", "any"]
WORDS += ["hang", "drop", "delay", "raise", "feasible", "stop", "null", "~", "yes", "1e-4"]

values = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-3, 25),
    st.integers(10**6, 10**30),
    st.integers(-(10**30), -(10**6)),
    st.floats(),
    st.floats(-100.0, 100.0),
    st.text(max_size=8),
    st.sampled_from(WORDS),
    st.lists(st.integers(0, 3), max_size=3),
    st.dictionaries(st.sampled_from(["x0", "nth", "call", "a"]), st.integers(0, 3), max_size=2),
)


def paths(document: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every path to a value in a document of nested dicts and lists (the root excluded)."""
    found: list[tuple[Any, ...]] = []
    items: Any = (
        document.items() if isinstance(document, dict) else enumerate(document)
        if isinstance(document, list) else ()
    )  # fmt: skip
    for key, value in items:
        found.append((*prefix, key))
        found.extend(paths(value, (*prefix, key)))
    return found


def parent(document: Any, path: tuple[Any, ...]) -> Any:
    for key in path[:-1]:
        document = document[key]
    return document


@st.composite
def mutated(draw: st.DrawFn) -> str:
    """A valid document with one to three structural mutations, as YAML."""
    document = copy.deepcopy(draw(st.sampled_from(BASES)))
    for _ in range(draw(st.integers(1, 3))):
        where = paths(document)
        kind = draw(st.sampled_from(["replace", "replace", "delete", "add"]))
        if not where or kind == "add":
            targets = [(), *[p for p in where if isinstance(parent(document, (*p, 0)), dict)]]
            path = draw(st.sampled_from(targets))
            holder = document
            for key in path:
                holder = holder[key]
            if isinstance(holder, dict):
                keys = ["speed", "x0", "tau", "rules", "seed", "wrold", "1"]
                holder[draw(st.sampled_from(keys))] = draw(values)
            continue
        path = draw(st.sampled_from(where))
        holder = parent(document, path)
        if kind == "delete":
            del holder[path[-1]]
        else:
            holder[path[-1]] = draw(values)
    return yaml.safe_dump(document, sort_keys=False)


@st.composite
def garbled(draw: st.DrawFn) -> str:
    """A valid document's text with characters inserted, cut or replaced; or garbage."""
    text = yaml.safe_dump(draw(st.sampled_from(BASES)), sort_keys=False)
    kind = draw(st.sampled_from(["insert", "cut", "truncate", "garbage"]))
    if kind == "garbage":
        return draw(st.text(max_size=60))
    at = draw(st.integers(0, len(text)))
    if kind == "insert":
        junk = draw(st.text(alphabet=":-[]{}&*!|>'\"#%@`,? \n\t\x00abc1", min_size=1, max_size=4))
        return text[:at] + junk + text[at:]
    if kind == "cut":
        return text[:at] + text[at + draw(st.integers(1, 10)) :]
    return text[:at]


documents = st.one_of(mutated(), mutated(), garbled())


def run_cli(text: str) -> tuple[int, str, str]:
    """``pacexec FILE --clock virtual`` in-process with ``text`` in FILE."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "fuzz.yaml"
        path.write_text(text, encoding="utf-8")
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            status = main([str(path), "--clock", "virtual"])
    return status, out.getvalue(), err.getvalue()


def check(status: int, out: str, err: str) -> None:
    """A run (0, or 1 for a fault, with a summary) or a refusal (2, one line); no crash."""
    assert "Traceback" not in err
    assert "internal error" not in err
    if status == 2:
        assert out == ""
        assert err.startswith("pacexec: error: ")
        assert err.count("\n") == 1
        assert err.endswith("\n")
        return
    assert status in (0, 1), (status, err)
    assert "  mission    " in out
    assert ("  outcome    fault: " in out) == (status == 1)
    lines = err.splitlines()
    # numpy's warnings from the planner (a line and its source line) are not the CLI's to
    # hide (they are reported to the planner); all the CLI itself says is one line per fault.
    warned = {i for i, line in enumerate(lines) if WARNING.match(line)}
    said = [line for i, line in enumerate(lines) if i not in warned and i - 1 not in warned]
    if warned:
        event("a warning on stderr")
    if status == 0:
        assert said == []
    else:
        assert len(said) == 1
        assert said[0].startswith("pacexec: ")
        assert " mission: fault: " in said[0]


class TestGeneratedScenarios:
    """Whatever the document, the loader and the CLI answer in a defined way."""

    @settings(
        max_examples=250,
        deadline=timedelta(seconds=5),
        suppress_health_check=[HealthCheck.too_slow],
    )
    @given(text=documents)
    def test_the_loader_gives_a_scenario_or_a_one_line_scenario_error(self, text: str) -> None:
        try:
            parse_scenario(text, source="fuzz.yaml")
        except ScenarioError as exc:
            message = str(exc)
        else:
            return
        assert "\n" not in message
        assert message.startswith("fuzz.yaml: ")

    @settings(
        max_examples=250,
        deadline=timedelta(seconds=5),
        suppress_health_check=[HealthCheck.too_slow],
    )
    @given(text=documents)
    def test_the_cli_runs_it_or_refuses_it_in_one_line(self, text: str) -> None:
        status, out, err = run_cli(text)
        event(f"exit status {status}")
        check(status, out, err)

    @settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(text=documents)
    def test_the_same_holds_through_python_dash_m_pacexec(self, text: str) -> None:
        with tempfile.TemporaryDirectory() as folder:
            path = Path(folder) / "fuzz.yaml"
            path.write_text(text, encoding="utf-8")
            proc = subprocess.run(
                [sys.executable, "-m", "pacexec", str(path), "--clock", "virtual"],
                capture_output=True,
                text=True,
                cwd=ROOT,
                env={**os.environ, "PYTHONPATH": str(ROOT)},
                timeout=60,
                check=False,
            )

        check(proc.returncode, proc.stdout, proc.stderr)
