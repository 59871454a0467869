"""Nothing in pacexec reads the wall clock for its own logic: all time comes from the running loop.

Every module of the package is parsed (AST, not grep) and each reference to a clock reader is
reported, whether it is called or only passed along: ``time.time``, ``time.monotonic``,
``time.perf_counter``, ``time.clock_gettime`` (and their ``_ns`` forms), ``datetime.now``,
``datetime.utcnow``, ``datetime.today`` and ``date.today``; and the CPU meters
``time.thread_time`` and ``time.process_time``, which only compute-charging may use. Calls of
``time.localtime``, ``gmtime``, ``ctime``, ``asctime`` and ``strftime`` without a time to
convert read the clock too and are reported. Imports are followed through aliases
(``import time as t``, ``from datetime import datetime as dt``, ``from time import *``);
``getattr`` and ``importlib`` tricks are not.

The allow-list below names each exception with its reason.
"""

from __future__ import annotations

import ast
from pathlib import Path
from typing import NamedTuple

import pytest

import pacexec

READERS = frozenset(
    f"time.{name}{suffix}"
    for name in (
        "time",
        "monotonic",
        "perf_counter",
        "clock_gettime",
        "thread_time",
        "process_time",
    )
    for suffix in ("", "_ns")
) | {
    "datetime.datetime.now",
    "datetime.datetime.utcnow",
    "datetime.datetime.today",
    "datetime.date.today",
}
# Converters that read the clock when given no time: name -> how many arguments come before it.
CONVERTERS = {"time.localtime": 0, "time.gmtime": 0, "time.ctime": 0, "time.asctime": 0}
CONVERTERS["time.strftime"] = 1

ALLOWED = {
    ("pacexec._clock.compute", "time.thread_time"): (
        "compute(fn, factor=k) charges k times the CPU time fn used in the thread that ran it:"
        " measuring compute, not telling time"
    ),
}


class Finding(NamedTuple):
    module: str
    line: int
    name: str


class _Checker(ast.NodeVisitor):
    def __init__(self, module: str) -> None:
        self.module = module
        self.aliases: dict[str, str] = {}  # local name -> qualified name
        self.findings: set[Finding] = set()

    def report(self, node: ast.AST, name: str) -> None:
        self.findings.add(Finding(self.module, getattr(node, "lineno", 0), name))

    def visit_Import(self, node: ast.Import) -> None:
        for alias in node.names:
            if alias.asname:
                self.aliases[alias.asname] = alias.name
            else:
                top = alias.name.partition(".")[0]
                self.aliases[top] = top

    def visit_ImportFrom(self, node: ast.ImportFrom) -> None:
        if node.level or node.module is None:
            return
        for alias in node.names:
            if alias.name == "*":
                if node.module in {"time", "datetime"}:
                    self.report(node, f"{node.module}.*")
                continue
            qualified = f"{node.module}.{alias.name}"
            self.aliases[alias.asname or alias.name] = qualified
            if qualified in READERS:
                self.report(node, qualified)

    def qualified(self, node: ast.expr) -> str | None:
        if isinstance(node, ast.Name):
            return self.aliases.get(node.id)
        if isinstance(node, ast.Attribute):
            base = self.qualified(node.value)
            return None if base is None else f"{base}.{node.attr}"
        return None

    def visit_Attribute(self, node: ast.Attribute) -> None:
        name = self.qualified(node)
        if name in READERS:
            self.report(node, name)
        else:
            self.generic_visit(node)

    def visit_Name(self, node: ast.Name) -> None:
        name = self.aliases.get(node.id)
        if name in READERS and isinstance(node.ctx, ast.Load):
            self.report(node, name)

    def visit_Call(self, node: ast.Call) -> None:
        name = self.qualified(node.func)
        if name in CONVERTERS and len(node.args) <= CONVERTERS[name] and not node.keywords:
            self.report(node, f"{name}()")
        self.generic_visit(node)


def wall_clock_uses(source: str, module: str = "<snippet>") -> list[Finding]:
    """Every read of the wall clock (or a CPU meter) in ``source``, in order."""
    checker = _Checker(module)
    tree = ast.parse(source)
    for node in ast.walk(tree):  # the imports first, wherever they are; then the uses
        if isinstance(node, ast.Import | ast.ImportFrom):
            checker.visit(node)
    checker.visit(tree)  # (the imports again: a finding is reported once)
    return sorted(checker.findings)


def package_modules() -> dict[str, Path]:
    """Every module of the installed pacexec package, by dotted name."""
    root = Path(pacexec.__file__).parent
    modules = {}
    for path in sorted(root.rglob("*.py")):
        parts = path.relative_to(root.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        modules[name] = path
    return modules


class TestThePackage:
    def test_no_module_reads_the_wall_clock_outside_the_allow_list(self) -> None:
        """Walking every module finds no clock read except the allowed ones."""
        findings = [
            finding
            for name, path in package_modules().items()
            for finding in wall_clock_uses(path.read_text(encoding="utf-8"), name)
            if (finding.module, finding.name) not in ALLOWED
        ]
        assert findings == []

    def test_every_allowed_use_is_still_there(self) -> None:
        """The allow-list has no stale entries: each names a use that exists."""
        modules = package_modules()
        for module, name in ALLOWED:
            found = wall_clock_uses(modules[module].read_text(encoding="utf-8"), module)
            assert name in {finding.name for finding in found}, (module, name)

    def test_the_walk_covers_the_whole_package(self) -> None:
        """The walk sees the package, its clock and its plugin, and the modules inside layers."""
        modules = set(package_modules())
        assert {"pacexec", "pacexec._clock", "pacexec._clock.loop", "pacexec.testing"} <= modules
        assert {
            "pacexec._model.world", "pacexec._planning.plans.forest", "pacexec._edges.cli"
        } <= modules  # fmt: skip


class TestTheChecker:
    @pytest.mark.parametrize(
        ("source", "name"),
        [
            ("import time\ntime.time()", "time.time"),
            ("import time\nnow = time.monotonic_ns()", "time.monotonic_ns"),
            ("import time as t\nt.perf_counter()", "time.perf_counter"),
            ("from time import perf_counter\n", "time.perf_counter"),
            ("from time import monotonic as m\nm()", "time.monotonic"),
            ("from time import *\n", "time.*"),
            ("import time\nclock = time.time\nclock()", "time.time"),
            ("import time\ntime.thread_time()", "time.thread_time"),
            ("import datetime\ndatetime.datetime.now()", "datetime.datetime.now"),
            ("import datetime as dt\ndt.date.today()", "datetime.date.today"),
            ("from datetime import datetime\ndatetime.utcnow()", "datetime.datetime.utcnow"),
            ("from datetime import datetime as DT\nDT.today()", "datetime.datetime.today"),
            ("from datetime import date\ndef f():\n    return date.today()", "datetime.date.today"),
            ("def f():\n    import time\n    return time.time()", "time.time"),
            ("import time\ntime.strftime('%Y')", "time.strftime()"),
            ("import time\ntime.localtime()", "time.localtime()"),
        ],
    )
    def test_a_clock_read_is_found(self, source: str, name: str) -> None:
        """Each way of reading the clock, direct or through an alias, is reported by name."""
        assert name in {finding.name for finding in wall_clock_uses(source)}

    @pytest.mark.parametrize(
        "source",
        [
            "import asyncio\nasyncio.get_running_loop().time()",
            "import time\ntime.sleep(0)",
            "import time\ntime.localtime(0)\ntime.strftime('%Y', time.gmtime(0))",
            "import datetime\ndatetime.datetime.fromtimestamp(0)",
            "def time():\n    return 0\ntime()",
            "from . import time\ntime.time()",
            "class A:\n    def now(self):\n        return 0\nA().now()",
        ],
    )
    def test_what_does_not_read_the_clock_is_not_reported(self, source: str) -> None:
        """Loop time, sleeps, conversions of given times and look-alike names pass."""
        assert wall_clock_uses(source) == []

    def test_a_finding_names_module_line_and_reader(self) -> None:
        """A finding says where: module, line and the reader's full name."""
        source = "import time\n\n\ndef f():\n    return time.perf_counter()\n"
        assert wall_clock_uses(source, "pacexec._bad") == [
            Finding("pacexec._bad", 5, "time.perf_counter")
        ]
