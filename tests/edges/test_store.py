"""The sweep's store survives a crash at any byte, refuses what it cannot trust, and says so.

Records are made up (no missions run) except in :class:`TestTheIssuesSession`, which replays
the command line on the tiny scenario.
"""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pacexec import load_scenario
from pacexec._edges.cli import main
from pacexec._edges.sweep import MissionRow, ResultStore, SweepSpec, TaskResult
from pacexec._errors import ScenarioError

ROOT = Path(__file__).resolve().parents[2]
TINY = ROOT / "scenarios" / "tiny.yaml"
SPEC = SweepSpec(load_scenario(TINY), p_values=(0.2, 0.4), samples=3, seed=1)
OTHER = SweepSpec(load_scenario(TINY), p_values=(0.2, 0.4), samples=3, seed=2)


def result(p: float, sample: int) -> TaskResult:
    row = MissionRow("parallel", 40.0 + sample, 8.0, 8.0, "gate", 2, 1, 1, "normal")
    return TaskResult(p, sample, 0.9 + sample / 100, 1000 + sample, (row,))


RESULTS = [result(p, s) for p in SPEC.p_values for s in range(SPEC.samples)]


def filled(folder: Path, spec: SweepSpec = SPEC) -> ResultStore:
    store = ResultStore(folder, spec)
    for r in RESULTS:
        store.append(r)
    return store


def load(store: ResultStore) -> tuple[list[TaskResult], str]:
    warnings = io.StringIO()
    return store.load(warnings=warnings), warnings.getvalue()


class TestTornRecords:
    """A last line without its newline is a record a crash cut short: dropped, and said."""

    def test_a_torn_last_record_is_dropped_said_and_cut_from_the_file(self, tmp_path: Path) -> None:
        store = filled(tmp_path)
        data = store.path.read_bytes()
        store.path.write_bytes(data[:-100])

        loaded, said = load(store)

        assert loaded == RESULTS[:-1]
        torn = len(data.splitlines()[-1]) - 99
        assert said == (
            f"pacexec sweep: {store.path}: dropped a torn last record ({torn} bytes, from a run"
            " that stopped while writing); its task runs again\n"
        )
        assert store.path.read_bytes() == b"".join(data.splitlines(keepends=True)[:-1])

    def test_a_record_appended_after_a_torn_one_is_whole(self, tmp_path: Path) -> None:
        store = filled(tmp_path)
        store.path.write_bytes(store.path.read_bytes()[:-7])
        load(store)
        store.append(RESULTS[-1])
        assert load(store) == (RESULTS, "")

    @settings(
        max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
    )
    @given(cut=st.integers(min_value=0))
    def test_a_crash_at_any_byte_loses_at_most_the_record_being_written(
        self, tmp_path_factory: pytest.TempPathFactory, cut: int
    ) -> None:
        folder = tmp_path_factory.mktemp("store")
        store = filled(folder)
        data = store.path.read_bytes()
        cut %= len(data) + 1
        store.path.write_bytes(data[:cut])

        loaded, said = load(store)

        whole = data[:cut].count(b"\n")
        assert loaded == RESULTS[:whole]
        assert bool(said) == (not data[:cut].endswith(b"\n") and cut > 0)
        for r in RESULTS[whole:]:  # the resumed run appends the rest
            store.append(r)
        assert load(store) == (RESULTS, "")


class TestCorruptRecords:
    """A whole line that is not a record of this sweep refuses the store in one line."""

    @pytest.mark.parametrize(
        ("line", "problem"),
        [
            pytest.param(b"garbage\n", "not a task record (JSONDecodeError: ", id="garbage"),
            pytest.param(b"[1, 2]\n", "a result of another sweep (fingerprint None", id="list"),
            pytest.param(b"\xff\xfe\n", "not a task record (JSONDecodeError: ", id="bytes"),
        ],
    )
    def test_a_line_that_is_not_a_record_names_the_file_and_line(
        self, tmp_path: Path, line: bytes, problem: str
    ) -> None:
        store = filled(tmp_path)
        lines = store.path.read_bytes().splitlines(keepends=True)
        store.path.write_bytes(b"".join(lines[:2]) + line + b"".join(lines[2:]))

        with pytest.raises(ScenarioError) as caught:
            store.load()

        message = str(caught.value)
        assert message.startswith(f"--out: {store.path}, line 3: {problem}")
        assert "\n" not in message

    def test_a_record_with_a_field_missing_is_corrupt(self, tmp_path: Path) -> None:
        store = filled(tmp_path)
        document = json.loads(store.path.read_text().splitlines()[0])
        del document["true_width"]
        store.path.write_text(json.dumps(document) + "\n")
        with pytest.raises(ScenarioError, match=r"line 1: not a task record \(KeyError: "):
            store.load()

    @settings(
        max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
    )
    @given(junk=st.binary(min_size=1, max_size=40), where=st.integers(min_value=0))
    def test_any_garbage_anywhere_loads_or_is_refused_in_one_line(
        self, tmp_path_factory: pytest.TempPathFactory, junk: bytes, where: int
    ) -> None:
        store = filled(tmp_path_factory.mktemp("store"))
        data = store.path.read_bytes()
        where %= len(data) + 1
        store.path.write_bytes(data[:where] + junk + data[where:])
        try:
            loaded, _said = load(store)
        except ScenarioError as exc:
            message = str(exc)
        else:
            message = ""
            assert {r.key for r in loaded} <= {r.key for r in RESULTS}
        assert "\n" not in message
        assert len(message) < 600


class TestRecordsCarryTheirSweep:
    """Each record names its sweep: a folder without sweep.json cannot adopt another's rows."""

    def test_rows_of_another_sweep_are_refused_without_the_header(self, tmp_path: Path) -> None:
        filled(tmp_path, OTHER)
        (tmp_path / "sweep.json").unlink()

        store = ResultStore(tmp_path, SPEC)
        with pytest.raises(ScenarioError) as caught:
            store.load()

        assert str(caught.value) == (
            f"--out: {store.path}, line 1: a result of another sweep (fingerprint "
            f"'{OTHER.fingerprint()}', this sweep {SPEC.fingerprint()}); choose another folder "
            "or delete it"
        )

    def test_its_own_rows_are_read_without_the_header(self, tmp_path: Path) -> None:
        filled(tmp_path)
        (tmp_path / "sweep.json").unlink()
        assert load(ResultStore(tmp_path, SPEC)) == (RESULTS, "")


class TestTheIssuesSession:
    """Issue 12's session: a torn store is resumed twice, then garbage is refused."""

    def test_a_torn_store_resumes_and_a_garbage_line_is_one_line_exit_2(
        self, tmp_path: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        out = tmp_path / "D"
        command = ["sweep", str(TINY), "--p", "0.2,0.4", "--samples", "2", "--workers", "1"]
        command += ["--out", str(out), "--strategies", "parallel", "sequential"]
        assert main(command) == 0
        store = out / "results.jsonl"
        whole = store.read_bytes()
        store.write_bytes(whole[:-100])
        capsys.readouterr()

        assert main(command) == 0
        first = capsys.readouterr()
        assert main(command) == 0
        second = capsys.readouterr()

        assert "(1 run, 3 resumed)" in first.out
        assert "dropped a torn last record" in first.err
        assert "(0 run, 4 resumed)" in second.out
        assert "dropped" not in second.err
        assert store.read_bytes() == whole
        store.write_bytes(whole + b"garbage\n")
        assert main(command) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"pacexec: error: --out: {store}, line 5: not a task record")
        assert err.count("\n") == 1
