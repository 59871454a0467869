"""The executive, its criteria and the planner know a world only through its interfaces
(WorldModel, CandidateSpace): no corridor names in their modules."""

from __future__ import annotations

import io
import tokenize
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "pacexec"
#: The corridor's own names (model page, section 1) and its line-only helpers.
CORRIDOR_NAMES = {
    "x0", "x_star", "x_gate", "l_after", "l_detour", "POSITION_TOLERANCE", "vision_sigma",
    "gate_destination", "detour_destination", "pass_cost", "detour_cost", "check_on_corridor",
}  # fmt: skip
#: The modules that must work for any world.
WORLD_FREE = sorted(
    [*ROOT.glob("_executive/*.py"), ROOT / "_model/space.py", ROOT / "_robot/protocol.py",
     ROOT / "_planning/report.py", ROOT / "_model/classification.py",
     ROOT / "_model/candidates.py",
     # the plan trees and their kernel; plans/reference.py is the corridor's own pure-Python
     # reference of them (an independent check, written from the corridor's formulas)
     *(p for p in ROOT.glob("_planning/plans/*.py") if p.name != "reference.py"),
     ROOT / "_planning/planner.py", ROOT / "_planning/episode.py",
     *ROOT.glob("_planning/hiding/*.py")]
)  # fmt: skip


def names_in(path: Path) -> set[str]:
    """The identifiers of a module's code (prose in docstrings and comments is not code)."""
    tokens = tokenize.generate_tokens(io.StringIO(path.read_text(encoding="utf-8")).readline)
    return {t.string for t in tokens if t.type == tokenize.NAME}


class TestTheWorldSeam:
    @pytest.mark.parametrize("path", WORLD_FREE, ids=lambda p: str(p.relative_to(ROOT)))
    def test_a_world_free_module_names_nothing_of_the_corridor(self, path: Path) -> None:
        assert names_in(path) & CORRIDOR_NAMES == set()

    def test_the_check_finds_a_corridor_name_where_there_is_one(self) -> None:
        assert "x_star" in names_in(ROOT / "_model/world.py")
