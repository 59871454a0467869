"""Every way a scenario can be wrong is caught before a mission starts, in one line.

The CLI runs each broken scenario in-process: exit status 2, nothing on stdout, exactly one line
on stderr naming the field and saying what was expected, and no traceback.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pacexec import DataSet, Scenario, ScenarioError, parse_scenario
from pacexec._edges.cli import main
from pacexec._planning.predictor import shipped_dataset_path

NAME = "bad.yaml"


def run_cli(capsys: pytest.CaptureFixture[str], path: Path, *options: str) -> tuple[int, str, str]:
    status = main([str(path), *options])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


CASES = [
    # YAML itself
    pytest.param("seed: 1\nworld: [\n", "line 3, column 1: expected the node content, but "
                 "found '<stream end>'", id="yaml-syntax"),
    pytest.param("planner:\n  n_bins: 4\n   tau: 1\n", "line 3, column 7: mapping values are "
                 "not allowed here", id="yaml-indentation"),
    pytest.param("seed: 1\nseed: 2\n", "line 2, column 1: duplicate key 'seed'", id="duplicate"),
    pytest.param("seed: 1\x00\n", "character 8: unacceptable character #x0000: special "
                 "characters are not allowed", id="nul-character"),
    pytest.param("a: &x [*x]\n", "line 1, column 4: found unconstructable recursive node",
                 id="recursive-alias"),
    pytest.param("", "the document is empty; expected a mapping such as 'world: {...}'",
                 id="empty"),
    pytest.param("# nothing but a comment\n", "the document is empty; expected a mapping such "
                 "as 'world: {...}'", id="only-a-comment"),
    pytest.param("- 1\n- 2\n", "expected a mapping at the top level, got list", id="a-list"),
    pytest.param("just some words\n", "expected a mapping at the top level, got str",
                 id="a-string"),
    # unknown keys
    pytest.param("wrold: {}\n", "wrold: unknown key; expected one of description, world, "
                 "world2d, true_width, seed, strategy, clock, robot, consistency, planner, "
                 "executive, faults",
                 id="top-key"),
    pytest.param("world: {speed: 1}\n", "world.speed: unknown key; expected one of x0, x_star, "
                 "x_gate, l_after, l_detour, v_max, t_obs, robot_width, sigma0, mu0, p_passable, "
                 "vision_a, vision_n, k, detour_now", id="world-key"),
    pytest.param("planner: {grid: 21}\n", "planner.grid: unknown key; expected one of n_grid, "
                 "n_bins, tau, timing, factor, min_reach, spacing, data", id="planner-key"),
    pytest.param("executive: {retries: 1}\n", "executive.retries: unknown key; expected one of "
                 "call_timeout, max_episodes, observe_retries, observe_fallback",
                 id="executive-key"),
    pytest.param("1: 2\n", "1: Keys should be strings, got 1", id="a-number-as-key"),
    # the planner settings that the world held before 0.2
    pytest.param("world: {tau: 0.05}\n", "world: tau is a planner setting now: give it as "
                 "planner.tau in a scenario, or PlannerSettings(tau=...) in Python",
                 id="tau-in-the-world"),
    pytest.param("world: {n_grid: 21}\n", "world: n_grid is a planner setting now: give it as "
                 "planner.n_grid in a scenario, or PlannerSettings(n_grid=...) in Python",
                 id="n-grid-in-the-world"),
    pytest.param("world: {p_passable: 0.4, n_bins: 8}\n", "world: n_bins is a planner setting "
                 "now: give it as planner.n_bins in a scenario, or PlannerSettings(n_bins=...) "
                 "in Python", id="n-bins-in-the-world"),
    # wrong types
    pytest.param("world: {v_max: fast}\n", "world.v_max: Input should be a valid number, got "
                 "'fast'", id="string-for-a-speed"),
    pytest.param("world: {v_max: true}\n", "world.v_max: Input should be a valid number, got "
                 "True", id="boolean-for-a-speed"),
    pytest.param("world: {detour_now: no}\n", "line 1, column 21: 'no' is a boolean in YAML "
                 "1.1 and a string in YAML 1.2, which scenarios follow; write true or false, or "
                 "quote a string", id="yaml-1.1-boolean"),
    pytest.param("world: {detour_now: 'no'}\n", "world.detour_now: Input should be a valid "
                 "boolean, got 'no'", id="string-for-a-switch"),
    pytest.param("seed: '3'\n", "seed: Input should be a valid integer, got '3'",
                 id="string-for-a-seed"),
    pytest.param("seed: 2.5\n", "seed: Input should be a valid integer, got 2.5",
                 id="float-for-a-seed"),
    pytest.param("planner: {n_grid: 21.0}\n", "planner.n_grid: Input should be a valid integer, "
                 "got 21.0", id="float-for-a-count"),
    pytest.param("world: 5\n", "world: Input should be a valid dictionary or instance of World, "
                 "got 5", id="number-for-a-section"),
    pytest.param("description: 2024-01-01\n", "description: Input should be a valid string, "
                 "got datetime.date(2024, 1, 1)", id="date-for-a-string"),
    pytest.param("strategy: hasty\n", "strategy: Input should be 'parallel', 'sequential', "
                 "'oracle', 'naive', 'hiding', 'sliced', 'prepared', 'sliced-nearest' or "
                 "'goodwin', got 'hasty'", id="unknown-strategy"),
    pytest.param("clock: sundial\n", "clock: Input should be 'virtual' or 'wall', got "
                 "'sundial'", id="unknown-clock"),
    # out-of-range values
    pytest.param("world: {v_max: 0}\n", "world.v_max: Input should be greater than 0, got 0",
                 id="zero-speed"),
    pytest.param("world: {v_max: -1}\n", "world.v_max: Input should be greater than 0, got -1",
                 id="negative-speed"),
    pytest.param("world: {v_max: .inf}\n", "world.v_max: Input should be a finite number, got "
                 "inf", id="infinite-speed"),
    pytest.param("world: {v_max: .nan}\n", "world.v_max: Input should be a finite number, got "
                 "nan", id="nan-speed"),
    pytest.param("world: {robot_width: 0}\n", "world.robot_width: Input should be greater than "
                 "0, got 0", id="zero-width"),
    pytest.param("world: {mu0: -0.2}\n", "world.mu0: Input should be greater than 0, got -0.2",
                 id="negative-prior-width"),
    pytest.param("true_width: -1\n", "true_width: Input should be greater than 0, got -1",
                 id="negative-true-width"),
    pytest.param("world: {sigma0: 0}\n", "world.sigma0: Input should be greater than 0, got 0",
                 id="zero-prior-spread"),
    pytest.param("world: {t_obs: -2}\n", "world.t_obs: Input should be greater than or equal to "
                 "0, got -2", id="negative-observation-time"),
    pytest.param("world: {l_detour: 0}\n", "world.l_detour: Input should be greater than 0, got "
                 "0", id="zero-detour"),
    pytest.param("world: {p_passable: 1}\n", "world.p_passable: Input should be less than 1, "
                 "got 1", id="certain-probability"),
    pytest.param("world: {p_passable: -0.1}\n", "world.p_passable: Input should be greater "
                 "than 0, got -0.1", id="negative-probability"),
    pytest.param("planner: {min_reach: 1.5}\n", "planner.min_reach: Input should be less than "
                 "1, got 1.5", id="probability-above-1"),
    pytest.param("planner: {n_grid: 1}\n", "planner.n_grid: Input should be greater than or equal "
                 "to 2, got 1", id="too-few-grid-points"),
    pytest.param("planner: {n_bins: 0}\n", "planner.n_bins: Input should be greater than or equal "
                 "to 1, got 0", id="no-bins"),
    pytest.param("executive: {max_episodes: 0}\n", "executive.max_episodes: Input should be "
                 "greater than or equal to 1, got 0", id="no-episodes"),
    pytest.param("executive: {observe_retries: -1}\n", "executive.observe_retries: Input should "
                 "be greater than or equal to 0, got -1", id="negative-retries"),
    pytest.param("executive: {call_timeout: 0}\n", "executive.call_timeout: Input should be "
                 "greater than 0, got 0", id="zero-deadline"),
    pytest.param("seed: -1\n", "seed: Input should be greater than or equal to 0, got -1",
                 id="negative-seed"),
    pytest.param("planner: {factor: 1.0e+9}\n", "planner.factor: Input should be less than or "
                 "equal to 1000000, got 1000000000.0", id="huge-slowdown"),
    # inconsistent values
    pytest.param("world: {x0: 12}\n", "world: x0 must lie before x_star; got x0=12.0, "
                 "x_star=10.0", id="start-beyond-x-star"),
    pytest.param("world: {x0: 10}\n", "world: x0 must lie before x_star; got x0=10.0, "
                 "x_star=10.0", id="start-at-x-star"),
    pytest.param("world: {x_gate: 9}\n", "world: x_star must not lie beyond x_gate; got "
                 "x_star=10.0, x_gate=9.0", id="gate-before-x-star"),
    pytest.param("world: {mu0: 0.8, p_passable: 0.5}\n", "world: give mu0 or p_passable, not "
                 "both", id="two-priors"),
    pytest.param("world: {v_max: 1.0e-9}\n", "world: a drive of 56 m at v_max 1e-09 m/s takes "
                 "5.6e+10 s; expected at most 1e+09 s (shorter distances or a higher v_max)",
                 id="a-drive-of-centuries"),
    pytest.param("world: {t_obs: 1.0e+10}\n", "world.t_obs: expected at most 1e+09 s, got "
                 "10000000000.0", id="an-observation-of-centuries"),
    pytest.param("planner: {tau: 1.0e+8}\n", "planner: the first planning cycle would take tau "
                 "x n_bins x n_grid = 1.68e+10 s; expected at most 1e+09 s",
                 id="a-planning-cycle-of-centuries"),
    pytest.param("world: {vision_a: 1.0e-8}\nplanner: {n_grid: 10001}\n", "planner.n_grid: "
                 "vision noise s(x) = vision_a * (x_star - x)^vision_n must lie within [1e-09, "
                 "1e+06] m on the grid before x_star; got 10^-14 m one grid step before x_star "
                 "and 10^-6 m at x0", id="a-grid-too-fine-for-the-vision"),
    pytest.param("world: {vision_a: 1.0e-12}\n", "world: vision noise s(x) = vision_a * "
                 "(x_star - x)^vision_n must lie within [1e-09, 1e+06] m on the grid before "
                 "x_star; got 10^-10 m at x0", id="a-vision-too-exact-at-x0"),
    pytest.param("executive: {call_timeout: 1.0e+10}\n", "executive.call_timeout: Input should "
                 "be less than or equal to 1000000000, got 10000000000.0", id="a-huge-deadline"),
    pytest.param("executive: {call_timeout: null}\nfaults: {rules: [{call: stop, nth: 1, "
                 "effect: hang}]}\n", "faults.rules.0.effect: a call that hangs needs a "
                 "deadline; give executive.call_timeout (it is null)",
                 id="a-hang-without-deadline"),
    pytest.param("faults: {rules: [{call: observe}]}\n", "faults.rules.0: give nth (pick the "
                 "n-th call) or probability (pick each call at random), exactly one of them",
                 id="a-rule-without-nth"),
    pytest.param("faults: {rules: [{call: observe, nth: 1, effect: delay, delay: 2.0e+9}]}\n",
                 "faults.rules.0.delay: expected at most 1e+09 s, got 2000000000.0",
                 id="a-delay-of-centuries"),
    pytest.param("world: {v_max: -1, t_obs: -2}\nseed: -3\n", "world.v_max: Input should be "
                 "greater than 0, got -1 (and 2 more problems)", id="several-problems"),
]  # fmt: skip


class TestBrokenDocuments:
    """Each broken document: exit 2 and one line naming the field and what was expected."""

    @pytest.mark.parametrize(("text", "problem"), CASES)
    def test_it_is_caught_before_the_mission_with_one_line(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path, text: str, problem: str
    ) -> None:
        path = tmp_path / NAME
        path.write_text(text, encoding="utf-8")
        status, out, err = run_cli(capsys, path)

        assert (status, out) == (2, "")
        assert err == f"pacexec: error: {path}: {problem}\n"

    @pytest.mark.parametrize(("text", "problem"), CASES)
    def test_the_loader_raises_the_same_scenario_error(self, text: str, problem: str) -> None:
        with pytest.raises(ScenarioError) as info:
            parse_scenario(text, source=NAME)

        assert str(info.value) == f"{NAME}: {problem}"
        assert problem.startswith(info.value.field)

    def test_a_scenario_built_in_code_is_checked_the_same_way(self) -> None:
        with pytest.raises(ValueError, match="a drive of 56 m at v_max 1e-09 m/s"):
            Scenario.model_validate({"world": {"v_max": 1e-9}})


class TestBrokenFiles:
    """Files that cannot be read, or are not text."""

    def test_a_missing_file(self, capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
        status, _, err = run_cli(capsys, tmp_path / "nope.yaml")

        assert (status, err) == (2, f"pacexec: error: {tmp_path / 'nope.yaml'}: no such file\n")

    def test_a_directory(self, capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
        status, _, err = run_cli(capsys, tmp_path)

        assert (status, err) == (
            2,
            f"pacexec: error: {tmp_path}: is a directory, expected a YAML file\n",
        )

    def test_an_empty_file(self, capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
        path = tmp_path / NAME
        path.touch()
        status, _, err = run_cli(capsys, path)

        assert (status, err) == (
            2,
            f"pacexec: error: {path}: the document is empty; expected a mapping such as "
            "'world: {...}'\n",
        )

    def test_a_binary_file(self, capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
        path = tmp_path / NAME
        path.write_bytes(b"\x89PNG\r\n\x1a\n\xff\xfe")
        status, _, err = run_cli(capsys, path)

        assert (status, err) == (
            2,
            f"pacexec: error: {path}: not UTF-8 text (invalid start byte)\n",
        )


def save_data(path: Path, **params: int) -> Path:
    rng = np.random.default_rng(0)
    dc_ub, sigma2, p, improvement = (rng.random(20) for _ in range(4))
    DataSet(dc_ub, sigma2, p, improvement, {"n_grid": 21, "n_bins": 8, **params}).save(path)
    return path


class TestLearnedData:
    """``planner.data``: the file must exist, be a data set, and fit the scenario."""

    def problem(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path, data: Path, planner: str = ""
    ) -> tuple[int, str]:
        path = tmp_path / NAME
        path.write_text(f"planner: {{data: '{data}'{planner}}}\n", encoding="utf-8")
        status, out, err = run_cli(capsys, path)
        assert out == "" or status == 0
        prefix = f"pacexec: error: {path}: planner.data: "
        return status, err.removeprefix(prefix) if err.startswith(prefix) else err

    def test_a_missing_data_set(self, capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
        data = tmp_path / "nope.npz"

        assert self.problem(capsys, tmp_path, data) == (
            2,
            f"no learned data set at {data}; make one with `python -m pacexec learn --out FILE`\n",
        )

    def test_a_file_that_is_not_a_data_set(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        data = tmp_path / "notes.npz"
        data.write_text("not a data set")
        status, problem = self.problem(capsys, tmp_path, data)

        assert (status, problem.startswith(f"{data} is not a readable data set")) == (2, True)
        assert problem.count("\n") == 1

    def test_a_data_set_for_another_grid(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        data = save_data(tmp_path / "coarse.npz", n_grid=11)

        assert self.problem(capsys, tmp_path, data) == (
            2,
            f"{data} was learned with n_grid=11, but the scenario's planner has n_grid=21; "
            "expected a data set learned for the scenario's parameters (or null: the shipped "
            "one)\n",
        )

    def test_a_planner_with_other_bins_than_its_data_set(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        status, problem = self.problem(capsys, tmp_path, shipped_dataset_path(), ", n_bins: 4")

        assert status == 2
        assert "was learned with n_bins=8, but the scenario's planner has n_bins=4" in problem

    def test_a_data_set_that_fits_runs(
        self, capsys: pytest.CaptureFixture[str], tmp_path: Path
    ) -> None:
        data = save_data(tmp_path / "mine.npz")

        assert self.problem(capsys, tmp_path, data) == (0, "")
