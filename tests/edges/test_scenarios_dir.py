"""Every file in scenarios/ runs through the CLI and shows what its comment says."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pacexec._edges.cli import main
from pacexec._edges.mission import run_mission_sync
from pacexec._edges.scenario import load_scenario
from pacexec._edges.trace import MemorySink, Trace
from pacexec._executive import STRATEGIES

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
FILES = sorted(SCENARIOS.glob("*.yaml"))


def test_the_paper_cases_and_the_default_are_there() -> None:
    names = {f.name for f in FILES}
    assert {"default.yaml", "p010.yaml", "p025.yaml", "p040.yaml", "p080.yaml"} <= names


class TestEveryScenario:
    """Each scenario file is valid, commented, and runs every strategy through the CLI."""

    @pytest.mark.parametrize("path", FILES, ids=[f.name for f in FILES])
    def test_it_runs_every_strategy_through_the_cli(
        self, path: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        status = main([str(path), "--strategy", "all", "--json"])
        results = json.loads(capsys.readouterr().out)

        assert status == 0
        assert [r["outcome"] for r in results] == ["normal"] * len(STRATEGIES)

    @pytest.mark.parametrize("path", FILES, ids=[f.name for f in FILES])
    def test_it_says_what_it_shows(self, path: Path) -> None:
        text = path.read_text()

        assert text.startswith("# ")
        assert "Shows:" in text
        assert load_scenario(path).description


class TestPaperCases:
    """The four cases of the paper's Fig. 11 (initial p_passable 0.1, 0.25, 0.4, 0.8)."""

    @pytest.mark.parametrize(
        ("name", "p"), [("p010", 0.1), ("p025", 0.25), ("p040", 0.4), ("p080", 0.8)]
    )
    def test_each_has_its_initial_p_passable(self, name: str, p: float) -> None:
        assert load_scenario(SCENARIOS / f"{name}.yaml").world.p_passable == p

    def test_the_fss_lies_nearer_x_star_as_p_passable_grows(self) -> None:
        firsts = []
        for name in ("p010", "p025", "p040", "p080"):
            sink = MemorySink()
            run_mission_sync(load_scenario(SCENARIOS / f"{name}.yaml"), trace=Trace(sink))
            cycle0 = next(e for e in sink.events if e["event"] == "cycle")
            firsts.append(sum(cycle0["fss"]) / len(cycle0["fss"]) if cycle0["fss"] else 10.0)

        assert firsts == sorted(firsts)

    def test_sequential_planning_is_a_visible_share_of_the_mission_at_p_0_4(self) -> None:
        scenario = load_scenario(SCENARIOS / "p040.yaml")
        shares = [
            r.planning_time / r.mission_time
            for r in (run_mission_sync(scenario, strategy="sequential", seed=s) for s in range(10))
        ]

        assert sum(shares) / len(shares) >= 0.1
