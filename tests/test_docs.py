"""What the README and docs/ show beyond the quick start is what pacexec does.

The README's embedding example prints what its output block says and type-checks under
``mypy --strict`` without the pydantic plugin; the installed ``pacexec`` command runs as the
README shows; docs/robot.md's code runs and its sample output is the fit example's; every
default and figure docs/ states is the code's, and every relative link leads to a file.
"""

from __future__ import annotations

import ast
import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.test_readme import README, block_after, python_blocks

ROOT = Path(__file__).resolve().parent.parent
GUIDE = (ROOT / "docs" / "robot.md").read_text()


def run_python(source: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", source], cwd=ROOT, capture_output=True, text=True, timeout=120,
        check=False,
    )  # fmt: skip


def guide_blocks() -> list[str]:
    """The Python blocks of docs/robot.md."""
    return re.findall(r"```python\n(.*?)```", GUIDE, re.DOTALL)


def embedding_example() -> str:
    [source] = [b for b in python_blocks() if "pacexec.Executive(" in b]
    return source


class TestTheReadme:
    @pytest.mark.slow
    def test_the_embedding_example_prints_its_output_block(self) -> None:
        done = run_python(embedding_example())

        assert (done.returncode, done.stderr) == (0, "")
        assert done.stdout == block_after("embedding-output")

    @pytest.mark.slow
    def test_the_installed_command_runs_as_shown(self) -> None:
        command = block_after("installed-command").strip()
        assert command == ".venv/bin/pacexec --version && .venv/bin/pacexec help"
        installed = shutil.which("pacexec", path=str(Path(sys.executable).parent))
        assert installed is not None, "the pacexec command is not installed beside python"

        version = subprocess.run(
            [installed, "--version"], capture_output=True, text=True, check=True
        )
        helped = subprocess.run([installed, "help"], capture_output=True, text=True, check=True)

        assert version.stdout.startswith("pacexec 0.")
        assert helped.stdout.startswith("usage: pacexec ")

    @pytest.mark.slow
    @pytest.mark.parametrize(
        ("marker", "argv", "stream"),
        [
            ("verbose-output", ["scenarios/default.yaml", "-v"], "stderr"),
            ("faults-output", ["scenarios/faults.yaml"], "stdout"),
        ],
    )
    def test_its_output_excerpts_are_real_output(
        self, marker: str, argv: list[str], stream: str
    ) -> None:
        done = subprocess.run(
            [sys.executable, "-m", "pacexec", *argv], cwd=ROOT, capture_output=True, text=True,
            check=True,
        )  # fmt: skip

        printed = getattr(done, stream).splitlines()
        for line in block_after(marker).splitlines():
            assert line in printed

    def test_it_installs_extras_from_the_clone_not_an_index(self) -> None:
        assert "pip install '.[plot]'" in README
        assert "pip install 'pacexec[plot]'" not in README

    @pytest.mark.slow
    def test_user_code_type_checks_without_the_pydantic_plugin(
        self, tmp_path: Path, pytestconfig: pytest.Config
    ) -> None:
        """``mypy --strict`` on the README's and docs/robot.md's Python, with a config of the
        user's: no plugin. One run for every snippet; its cache is kept in pytest's cache
        folder, so a second run re-checks only what changed (mypy's cache is keyed by the
        files' contents: a changed snippet or pacexec module is checked afresh)."""
        sources = [*python_blocks(), *guide_blocks()]
        for i, source in enumerate(sources):
            (tmp_path / f"example_{i}.py").write_text(source)
        (tmp_path / "mypy.ini").write_text("[mypy]\nstrict = True\n")
        cache = getattr(pytestconfig, "cache", None)
        folder = tmp_path / "cache" if cache is None else cache.mkdir("mypy-user-code")
        done = subprocess.run(
            [sys.executable, "-m", "mypy", "--config-file", "mypy.ini", "--cache-dir",
             str(folder), "."],
            cwd=tmp_path, capture_output=True, text=True, timeout=180, check=False,
        )  # fmt: skip

        assert done.returncode == 0, done.stdout + done.stderr
        assert f"no issues found in {len(sources)} source files" in done.stdout


class TestTheRobotGuide:
    def test_the_readme_links_it(self) -> None:
        assert "(docs/robot.md)" in README

    @pytest.mark.slow
    def test_its_python_runs(self) -> None:
        # A block marked with its output is run (and its output compared) by
        # TestTheDocsStayTrue.test_an_example_marked_with_its_output_prints_it: not twice.
        marked = set(marked_examples(GUIDE))
        unmarked = [source for source in guide_blocks() if source not in marked]
        for source in unmarked:
            done = run_python(source)
            assert done.returncode == 0, done.stderr

    @pytest.mark.slow
    def test_its_sample_output_is_what_the_fit_example_prints(self) -> None:
        [shown] = re.findall(r"```text\n(vision_errors.csv.*?)```", GUIDE, re.DOTALL)
        done = subprocess.run(
            [sys.executable, "examples/fit_vision.py"], cwd=ROOT, capture_output=True, text=True,
            check=False,
        )  # fmt: skip

        assert done.stdout == shown

    def test_it_names_every_coroutine_of_the_robot_protocol_with_its_signature(self) -> None:
        for signature in (
            "async def position(self) -> float",
            "async def move_to(self, target: float, speed: float) -> float",
            "async def stop(self) -> float",
            "async def arrived(self) -> float",
            "async def observe(self, duration: float) -> float",
        ):
            assert signature in GUIDE


DOCS = sorted((ROOT / "docs").glob("*.md"))
#: The pages written by hand: docs/api.md is the docstrings verbatim (generated), which give
#: some defaults in other units ("tau = 50 ms").
WRITTEN = [page for page in DOCS if page.name != "api.md"]
MODEL = (ROOT / "docs" / "model.md").read_text()
#: A number as the docs write a default: 2, 0.05, 1e-06, -3.5.
NUMBER = r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?"


def prose(text: str) -> str:
    """``text`` without its fenced code blocks (links and headings there are not the page's)."""
    return re.sub(r"^```.*?^```", "", text, flags=re.DOTALL | re.MULTILINE)


def links(text: str) -> list[str]:
    """The targets of the Markdown links of ``text``, outside code blocks."""
    return re.findall(r"\]\(([^)\s]+)\)", prose(text))


def anchors(text: str) -> set[str]:
    """The anchors GitHub makes of the headings of ``text`` (lower case, punctuation dropped,
    spaces as hyphens, a repeated one numbered)."""
    seen: dict[str, int] = {}
    out: set[str] = set()
    for heading in re.findall(r"^#{1,6} (.+)$", prose(text), re.MULTILINE):
        slug = re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")
        n = seen.get(slug, 0)
        seen[slug] = n + 1
        out.add(slug if n == 0 else f"{slug}-{n}")
    return out


def tables(text: str) -> list[list[list[str]]]:
    """Every table of ``text`` as rows of cells, its header first (the rule line dropped)."""
    found: list[list[list[str]]] = []
    current: list[list[str]] = []
    for line in [*prose(text).splitlines(), ""]:
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if not all(re.fullmatch(r":?-+:?", c) for c in cells):
                current.append(cells)
        elif current:
            found.append(current)
            current = []
    return found


def unquoted(cell: str) -> str:
    return cell.strip().removeprefix("`").removesuffix("`")


def checked_rows(text: str) -> list[tuple[str, str, str]]:
    """(symbol, code, stated value) of every row of a table with an "in code" column and a
    "default" or "value" column: the figures the page says the code holds."""
    rows: list[tuple[str, str, str]] = []
    for header, *body in tables(text):
        names = [h.lower() for h in header]
        if "in code" not in names or not {"default", "value"} & set(names):
            continue
        code = names.index("in code")
        value = names.index("default") if "default" in names else names.index("value")
        rows += [(row[0], unquoted(row[code]), unquoted(row[value])) for row in body]
    return rows


def evaluated(code: str) -> object:
    """What the code says: ``code`` evaluated with pacexec's public names in scope.

    A private module the expression names (``pacexec._planning.learning.family2d.X``) is
    imported first, so the answer does not depend on what other tests happened to import."""
    import importlib

    import pacexec

    for dotted in re.findall(r"\bpacexec(?:\.\w+)+", code):
        parts = dotted.split(".")
        for end in range(len(parts), 1, -1):  # the longest prefix that is a module
            try:
                importlib.import_module(".".join(parts[:end]))
            except ImportError:
                continue
            break
    scope: dict[str, object] = {name: getattr(pacexec, name) for name in pacexec.__all__}
    scope["pacexec"] = pacexec
    return eval(code, scope)  # the docs' own expressions, nothing from outside


def same(stated: object, actual: object) -> bool:
    numbers = (int, float)
    if isinstance(stated, numbers) and isinstance(actual, numbers):
        if isinstance(stated, bool) or isinstance(actual, bool):
            return stated is actual
        return math.isclose(stated, actual, rel_tol=1e-12, abs_tol=0.0)
    return stated == actual


def marked_examples(text: str) -> dict[str, str]:
    """{source: output shown} of the Python blocks of ``text`` marked with their output."""
    block = r"((?:(?!```).)*)```"  # one block's text, up to its end
    pattern = rf"```python\n{block}\s*<!-- output -->\s*```text\n{block}"
    return dict(re.findall(pattern, text, re.DOTALL))


class TestTheDocsStayTrue:
    """docs/model.md (and any page of docs/) cannot go stale silently: its links lead to files
    and headings that exist, and every default or figure it states is the code's."""

    def test_the_readme_links_the_model_page(self) -> None:
        assert "(docs/model.md)" in README

    @pytest.mark.parametrize("page", [ROOT / "README.md", *DOCS], ids=lambda p: p.name)
    def test_every_relative_link_points_to_a_file_that_exists(self, page: Path) -> None:
        text = page.read_text()
        for target in links(text):
            if re.match(r"[a-z]+:", target):  # https:, mailto: ...
                continue
            path, _, anchor = target.partition("#")
            file = (page.parent / path).resolve() if path else page
            assert file.exists(), f"{page.name} links {target}: no such file"
            if anchor and file.suffix == ".md":
                assert anchor in anchors(file.read_text()), (
                    f"{page.name} links {target}: no such heading in {file.name}"
                )

    def test_the_model_page_states_the_defaults_of_world_and_planner_settings(self) -> None:
        stated = {code for _, code, _ in checked_rows(MODEL)}
        import pacexec

        for model, name in ((pacexec.World, "World"), (pacexec.PlannerSettings, "PlannerSettings")):
            for field in model.model_fields:
                assert f"{name}().{field}" in stated, f"docs/model.md does not state {field}"

    @pytest.mark.parametrize("page", DOCS, ids=lambda p: p.name)
    def test_every_default_and_figure_it_states_is_the_codes(self, page: Path) -> None:
        rows = checked_rows(page.read_text())
        assert rows or page.name != "model.md"
        for symbol, code, value in rows:
            actual = evaluated(code)
            assert same(ast.literal_eval(value), actual), (
                f"{page.name}: {symbol} is {value} on the page, {actual!r} in the code ({code})"
            )

    @pytest.mark.parametrize("page", WRITTEN, ids=lambda p: p.name)
    def test_a_symbol_set_to_a_number_in_the_text_has_its_default(self, page: Path) -> None:
        """A "K = 8" anywhere on a page must be the default that its table states for K."""
        defaults = {
            unquoted(symbol): ast.literal_eval(value)
            for symbol, _, value in checked_rows(MODEL)
            if re.fullmatch(r"`[^`]+`", symbol)
        }
        text = page.read_text()
        for symbol, default in defaults.items():
            pattern = rf"(?<![\w*^/.]){re.escape(symbol)} = ({NUMBER})(?![\w.])"
            for number in re.findall(pattern, text):
                assert same(float(number), default), (
                    f"{page.name} says {symbol} = {number}; its default is {default}"
                )
        for phrase, symbol in ((r"(\d+) grid points", "n_grid"), (r"(\d+) bins", "K")):
            for number in re.findall(phrase, text):
                assert int(number) == defaults[symbol], f"{page.name}: {number} {phrase[6:]}"

    def test_it_names_every_strategy_and_the_world_interface(self) -> None:
        import pacexec
        from pacexec._model.space import WorldModel

        strategies = MODEL.split("### Strategies", 1)[1]
        for name in pacexec.STRATEGIES:
            assert f"| `{name}` |" in strategies
        worlds = MODEL.split("## 8. Other worlds", 1)[1]
        for member in (n for n in vars(WorldModel) if not n.startswith("_")):
            assert f"`{member}" in worlds, f"section 8 does not name WorldModel.{member}"

    @pytest.mark.parametrize("page", DOCS, ids=lambda p: p.name)
    def test_it_speaks_for_itself(self, page: Path) -> None:
        """No reference to a tracker's issue numbers or to pages users do not have."""
        text = page.read_text()
        assert not re.search(r"\bissues? \d", text, re.IGNORECASE)
        assert "model page" not in text

    @pytest.mark.slow
    @pytest.mark.parametrize("page", DOCS, ids=lambda p: p.name)
    def test_an_example_marked_with_its_output_prints_it(self, page: Path) -> None:
        for source, shown in marked_examples(page.read_text()).items():
            done = run_python(source)
            assert (done.returncode, done.stdout) == (0, shown), done.stderr

    def test_the_robot_guide_names_every_field_a_criterion_sees_and_every_fault(self) -> None:
        import dataclasses
        import typing

        import pacexec
        from pacexec._robot.faults import Effect

        sections = {
            "`pacexec.CycleView`,": pacexec.CycleView,
            "`pacexec.CycleReport`,": pacexec.CycleReport,
            "`pacexec.Verdict`,": pacexec.Verdict,
        }
        for title, cls in sections.items():
            table = GUIDE.split(title, 1)[1].split("\n\n", 2)[1]
            for field in dataclasses.fields(cls):
                assert f"| `{field.name}` |" in table, f"{title} lacks {field.name}"
        criteria = (ROOT / "pacexec" / "_executive" / "criteria.py").read_text()
        for case in re.findall(r'Verdict\((?:True|False), "([^"]+)"\)', criteria):
            assert f"`{case}`" in GUIDE, f"docs/robot.md does not name the case {case}"
        faults = GUIDE.split("## Injected faults", 1)[1]
        for effect in typing.get_args(Effect):
            assert f"| `{effect}`" in faults


class TestTheApiReference:
    """docs/api.md is generated from the docstrings by docs/make_api.py, and kept current."""

    @staticmethod
    def generated() -> str:
        import runpy

        script = runpy.run_path(str(ROOT / "docs" / "make_api.py"))
        text: str = script["render"]()
        return text

    def test_it_is_what_the_script_writes_now(self) -> None:
        page = (ROOT / "docs" / "api.md").read_text(encoding="utf-8")
        assert page == self.generated(), "docs/api.md is stale: run python docs/make_api.py"

    def test_it_has_a_section_for_every_public_name_and_the_readme_and_guide_link_it(
        self,
    ) -> None:
        import pacexec

        page = (ROOT / "docs" / "api.md").read_text(encoding="utf-8")
        for name in pacexec.__all__:
            assert f"\n### `{name}`\n" in page, f"docs/api.md has no section for {name}"
        assert "(docs/api.md)" in README
        assert "(api.md)" in GUIDE

    def test_it_lists_the_fields_and_their_values_a_robot_writer_needs(self) -> None:
        page = (ROOT / "docs" / "api.md").read_text(encoding="utf-8")
        fault_rule = page.split("### `FaultRule`", 1)[1].split("\n### ", 1)[0]
        assert "`Effect: 'raise' \\| 'hang' \\| 'delay' \\| 'drop'`" in fault_rule
        view = page.split("### `CycleView`", 1)[1].split("\n### ", 1)[0]
        assert "| `target_min` | `Point` | required | The farthest point consistent" in view
