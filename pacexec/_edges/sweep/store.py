"""The store that makes a sweep resumable: one finished task a line, and its fingerprint."""

from __future__ import annotations

import json
from pathlib import Path

from ..._errors import ScenarioError
from .results import TaskResult
from .spec import SweepSpec

__all__ = ["ResultStore"]


class ResultStore:
    """``results.jsonl`` (one task a line) and ``sweep.json`` (the fingerprint) in a folder."""

    def __init__(self, folder: Path, spec: SweepSpec) -> None:
        self.folder = folder
        self.path = folder / "results.jsonl"
        header = folder / "sweep.json"
        fingerprint = spec.fingerprint()
        if folder.exists() and not folder.is_dir():
            raise ScenarioError("--out", f"{folder} is not a folder")
        if header.exists():
            try:
                stored = json.loads(header.read_text()).get("fingerprint")
            except (json.JSONDecodeError, AttributeError):
                stored = None
            if stored != fingerprint:
                raise ScenarioError(
                    "--out",
                    f"{folder} holds a sweep of other parameters (fingerprint {stored}, this "
                    f"sweep {fingerprint}); choose another folder or delete it",
                )
        else:
            try:
                folder.mkdir(parents=True, exist_ok=True)
                header.write_text(json.dumps({"fingerprint": fingerprint}) + "\n")
            except OSError as exc:
                raise ScenarioError("--out", f"cannot write {folder}: {exc.strerror}") from None

    def load(self) -> list[TaskResult]:
        """The finished tasks (a last line cut short by an interrupted run is not one)."""
        if not self.path.exists():
            return []
        results: dict[tuple[float, int], TaskResult] = {}
        with self.path.open(encoding="utf-8") as handle:
            for line in handle:
                if line.endswith("\n"):
                    result = TaskResult.from_json(line)
                    results.setdefault(result.key, result)
        return list(results.values())

    def append(self, result: TaskResult) -> None:
        """Add one finished task: one whole line, flushed at once."""
        with self.path.open("a", encoding="utf-8") as handle:
            handle.write(result.to_json() + "\n")
            handle.flush()
