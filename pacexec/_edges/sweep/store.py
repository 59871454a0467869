"""The store that makes a sweep resumable: one finished task a line, each with its sweep's digest.

``results.jsonl`` holds one JSON object a line: a task's result and ``spec``, the fingerprint
of the sweep that made it (:meth:`SweepSpec.fingerprint`), so the results say which sweep they
belong to whatever the folder holds beside them; ``sweep.json`` repeats the fingerprint for a
reader. Reading the store (:meth:`ResultStore.load`):

- a last line without its newline is a record torn by a crash (a write cut short at any byte):
  it is dropped, the file cut back to its last whole line, and stderr says so; its task runs
  again;
- a whole line that is not a task record (garbage, a line from an appended torn one), or the
  record of another sweep, refuses the store in one line (:class:`ScenarioError`, exit 2) that
  names the file and the line: nothing is run, nothing is overwritten.
"""

from __future__ import annotations

import contextlib
import json
import sys
from pathlib import Path
from typing import TextIO

from ..._errors import ScenarioError, excerpt
from ..outputs import AtomicOutput
from .results import TaskResult
from .spec import SweepSpec

__all__ = ["ResultStore", "StoreWriteError"]


class StoreWriteError(OSError):
    """A finished task could not be added to the store (a full disk): the run ends there.

    ``path`` is the store's file and ``kept`` the tasks it holds, all whole.
    """

    def __init__(self, path: Path, reason: str, kept: int) -> None:
        super().__init__(f"cannot write {path}: {reason}")
        self.path = path
        self.reason = reason
        self.kept = kept


class ResultStore:
    """``results.jsonl`` (one task a line) and ``sweep.json`` (the fingerprint) in a folder."""

    def __init__(self, folder: Path, spec: SweepSpec) -> None:
        self.folder = folder
        self.path = folder / "results.jsonl"
        self.header = header = folder / "sweep.json"
        self.optimal_path = folder / "optimal.json"
        self.fingerprint = fingerprint = spec.fingerprint()
        self._appended = 0
        if folder.exists() and not folder.is_dir():
            raise ScenarioError("--out", f"{folder} is not a folder")
        for path in (self.path, header):
            if path.exists() and not path.is_file():  # a folder, a FIFO: not the store's file
                what = "a folder" if path.is_dir() else "not a regular file"
                raise ScenarioError(
                    "--out", f"{path} is {what}; expected the store's file (or none)"
                )
        if header.exists():
            try:
                stored = json.loads(header.read_text()).get("fingerprint")
            except (json.JSONDecodeError, AttributeError, UnicodeDecodeError):
                stored = None
            except OSError as exc:
                raise ScenarioError("--out", f"cannot read {header}: {exc.strerror}") from None
            if stored != fingerprint:
                raise ScenarioError(
                    "--out",
                    f"{folder} holds a sweep of other parameters (fingerprint "
                    f"{excerpt(stored)}, this sweep {fingerprint}); choose another folder or "
                    "delete it",
                )
        else:
            try:
                folder.mkdir(parents=True, exist_ok=True)
                header.write_text(json.dumps({"fingerprint": fingerprint}) + "\n")
            except OSError as exc:
                raise ScenarioError("--out", f"cannot write {folder}: {exc.strerror}") from None

    def load(self, *, warnings: TextIO | None = None) -> list[TaskResult]:
        """The finished tasks of this sweep; a torn last record is dropped (said on stderr)."""
        try:
            data = self.path.read_bytes()
        except FileNotFoundError:
            return []
        except OSError as exc:
            raise ScenarioError("--out", f"cannot read {self.path}: {exc.strerror}") from None
        whole = data.rfind(b"\n") + 1  # the bytes up to the last newline
        if whole < len(data):
            try:
                with self.path.open("r+b") as handle:
                    handle.truncate(whole)
            except OSError as exc:
                raise ScenarioError("--out", f"cannot write {self.path}: {exc.strerror}") from None
            print(
                f"pacexec sweep: {self.path}: dropped a torn last record ({len(data) - whole} "
                "bytes, from a run that stopped while writing); its task runs again",
                file=warnings or sys.stderr,
            )
        results: dict[tuple[float, int], TaskResult] = {}
        for number, line in enumerate(data[:whole].splitlines(), start=1):
            result = self._record(number, line)
            results.setdefault(result.key, result)
        self._appended = len(results)
        return list(results.values())

    def _record(self, number: int, line: bytes) -> TaskResult:
        where = f"{self.path}, line {number}"
        try:
            document = json.loads(line)
            spec = document.get("spec") if isinstance(document, dict) else None
            result = TaskResult.from_json(line.decode()) if spec == self.fingerprint else None
        except (ValueError, KeyError, TypeError, AttributeError) as exc:
            raise ScenarioError(
                "--out",
                f"{where}: not a task record ({type(exc).__name__}: {excerpt(str(exc))}); "
                f"got {excerpt(line)}; remove the line, or choose another folder",
            ) from None
        if result is None:
            raise ScenarioError(
                "--out",
                f"{where}: a result of another sweep (fingerprint {excerpt(spec)}, this sweep "
                f"{self.fingerprint}); choose another folder or delete it",
            )
        return result

    def load_optimal(self) -> dict[float, float]:
        """The optimal references this sweep's store keeps (``optimal.json``; p -> cost).

        Kept under the fingerprint, which holds the code's digest: another build, another
        scenario or data set recomputes them. An unreadable file is ignored (recomputed).
        """
        try:
            document = json.loads(self.optimal_path.read_text())
            if document.get("fingerprint") != self.fingerprint:
                return {}
            return {float(p): float(cost) for p, cost in document["costs"].items()}
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            return {}

    def save_optimal(self, costs: dict[float, float]) -> None:
        """Keep the optimal references (best effort: a failed write only costs a recomputation)."""
        by_p = {repr(p): cost for p, cost in costs.items()}
        document = {"fingerprint": self.fingerprint, "costs": by_p}
        with contextlib.suppress(OSError), AtomicOutput(self.optimal_path) as handle:
            handle.write(json.dumps(document, sort_keys=True) + "\n")

    def append(self, result: TaskResult) -> None:
        """Add one finished task: one whole line with this sweep's fingerprint, flushed at once."""
        document = {"spec": self.fingerprint, **json.loads(result.to_json())}
        try:
            with self.path.open("a", encoding="utf-8") as handle:
                handle.write(json.dumps(document, sort_keys=True) + "\n")
                handle.flush()
        except OSError as exc:
            # What was written of this line is a torn last record: the next load drops it.
            raise StoreWriteError(self.path, exc.strerror or str(exc), self._appended) from None
        self._appended += 1
