"""The layers of the design are a contract: import-linter checks it, and it fails when broken.

The contracts live in ``pyproject.toml`` (``[tool.importlinter]``). Besides running them on the
package, these tests break each one on purpose in a copy of the package and watch it fail, so a
contract that cannot fail would be caught too.
"""

from __future__ import annotations

import ast
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

import pacexec

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = Path(pacexec.__file__).parent
CONFIG = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
CONTRACTS = CONFIG["tool"]["importlinter"]["contracts"]
LINT = [sys.executable, "-c", "import sys; from importlinter.cli import lint_imports_command; "
        "sys.exit(lint_imports_command())"]  # fmt: skip


def lint(where: Path) -> subprocess.CompletedProcess[str]:
    """Run import-linter on the package under ``where`` with the project's contracts."""
    return subprocess.run(
        [*LINT, "--config", str(ROOT / "pyproject.toml"), "--no-cache"],
        cwd=where,
        env={"PYTHONPATH": str(where), "PATH": ""},
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )


def layered_names() -> set[str]:
    layers = next(c for c in CONTRACTS if c["id"] == "layers")["layers"]
    return {name.strip() for layer in layers for name in layer.split("|")}


@pytest.fixture(scope="module")
def copy_of_the_package(tmp_path_factory: pytest.TempPathFactory) -> Path:
    where = tmp_path_factory.mktemp("layers")
    shutil.copytree(PACKAGE, where / "pacexec", ignore=shutil.ignore_patterns("__pycache__"))
    return where


def break_it(where: Path, module: str, line: str) -> Path:
    """A copy of the package at ``where`` with ``line`` appended to ``module``'s file."""
    broken = where.parent / f"{where.name}-{abs(hash((module, line)))}"
    shutil.copytree(where, broken)
    path = broken / (module.replace(".", "/") + ".py")
    path.write_text(path.read_text(encoding="utf-8") + f"\n{line}\n", encoding="utf-8")
    return broken


class TestTheContracts:
    def test_the_package_keeps_every_contract(self) -> None:
        result = lint(PACKAGE.parent)
        assert result.returncode == 0, result.stdout + result.stderr
        assert f"Contracts: {len(CONTRACTS)} kept, 0 broken." in result.stdout

    def test_every_module_of_the_package_is_in_a_layer(self) -> None:
        """A new subpackage or top-level module must be placed in the layers, not forgotten."""
        public_faces = {"pacexec.__init__", "pacexec.lowlevel"}  # they may import every layer
        modules = {
            f"pacexec.{path.stem if path.is_file() else path.name}"
            for path in PACKAGE.iterdir()
            if (path.suffix == ".py" or (path / "__init__.py").exists())
        }
        assert modules - public_faces == layered_names()

    def test_the_root_is_a_table_of_contents_that_imports_only_layers(self) -> None:
        tree = ast.parse((PACKAGE / "__init__.py").read_text(encoding="utf-8"))
        sources = {
            node.module.split(".")[0]
            for node in tree.body
            if isinstance(node, ast.ImportFrom) and node.level == 1 and node.module
        }
        assert {f"pacexec.{s}" for s in sources} <= layered_names()


class TestAContractFailsWhenBroken:
    @pytest.mark.parametrize(
        ("module", "line", "contract"),
        [
            pytest.param(
                "pacexec._model.world", "from .._edges import cli", "Layers", id="upward-import"
            ),
            pytest.param(
                "pacexec._robot.simulated",
                "from .._planning import planner",
                "Layers",
                id="between-independent-siblings",
            ),
            pytest.param("pacexec._executive.criteria", "import pacexec", "Layers", id="the-root"),
            pytest.param(
                "pacexec._executive.results",
                "from . import executive",
                "No circles",
                id="a-circle",
            ),
        ],
    )
    def test_it_is_reported_broken(
        self, copy_of_the_package: Path, module: str, line: str, contract: str
    ) -> None:
        result = lint(break_it(copy_of_the_package, module, line))
        assert result.returncode == 1, result.stdout + result.stderr
        broken = [row for row in result.stdout.splitlines() if row.endswith("BROKEN")]
        assert len(broken) == 1
        assert broken[0].startswith(contract)


#: The most lines a module, and a class, may have: beyond these a reader loses the thread.
MAX_MODULE_LINES = 500
MAX_CLASS_LINES = 300


class TestSizes:
    def test_no_module_of_the_package_is_over_500_lines(self) -> None:
        sizes = {
            str(path.relative_to(PACKAGE)): len(path.read_text(encoding="utf-8").splitlines())
            for path in PACKAGE.rglob("*.py")
        }
        assert {name: n for name, n in sizes.items() if n > MAX_MODULE_LINES} == {}

    def test_no_class_of_the_package_is_over_300_lines(self) -> None:
        long = {}
        for path in PACKAGE.rglob("*.py"):
            for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
                if isinstance(node, ast.ClassDef) and node.end_lineno is not None:
                    n = node.end_lineno - node.lineno + 1
                    if n > MAX_CLASS_LINES:
                        long[f"{path.relative_to(PACKAGE)}:{node.name}"] = n
        assert long == {}
