"""The sweep's progress bar: one line on a terminal, nothing in a pipe or a file."""

from __future__ import annotations

import sys
from typing import TextIO

__all__ = ["Progress"]


class Progress:
    """A one-line progress bar on a terminal (stderr by default); silent elsewhere."""

    def __init__(self, total: int, done: int, stream: TextIO | None = None) -> None:
        self.total, self.done = total, done
        self.stream = sys.stderr if stream is None else stream
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = bool(isatty()) if callable(isatty) else False
        self._drawn = -1
        self._draw()

    def advance(self) -> None:
        self.done += 1
        self._draw()

    def _draw(self) -> None:
        if not self.enabled or self.total == 0:
            return
        percent = 100 * self.done // self.total
        if percent == self._drawn and self.done != self.total:
            return  # redraw once per percent: a long sweep writes a few hundred bytes
        self._drawn = percent
        width = 30
        filled = width * self.done // self.total
        bar = "#" * filled + "-" * (width - filled)
        self.stream.write(f"\rsweep [{bar}] {self.done}/{self.total} tasks {percent:3d}%")
        if self.done == self.total:
            self.stream.write("\n")
        self.stream.flush()
