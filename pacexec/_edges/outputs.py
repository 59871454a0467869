"""Output files (traces, charts, CSV tables): checked before the work, written atomically.

:func:`check_output` is called for every output path of a command before its first mission or
task runs, so a mistake costs nothing: the folder must exist and take a new file, the path must
not be a folder, nor the same file as an input (resolved, so a symbolic or hard link to the
scenario counts as the scenario) or as another output, and a chart's name must end in a format
matplotlib writes (:data:`PLOT_FORMATS`).

:class:`AtomicOutput` writes a regular file as a temporary file beside it (``.NAME.XXXX.tmp``
in the same folder), moved onto the path with :func:`os.replace` when complete: a reader never
sees half a file, and a failed or interrupted write leaves the old file as it was. A path that
exists and is not a regular file (``/dev/stdout``, a FIFO, ``/dev/null``) is written in place.
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import IO, Any

from .._errors import ScenarioError

__all__ = ["PLOT_FORMATS", "AtomicOutput", "check_output", "save_figure"]

#: The chart formats ``--plot`` accepts, by file name suffix (matplotlib writes them all).
PLOT_FORMATS = ("png", "pdf", "svg", "svgz", "eps", "ps", "jpg", "jpeg", "tif", "tiff", "webp")


def check_output(
    option: str,
    value: str | Path,
    *,
    inputs: Mapping[str, str | Path | None] = {},
    formats: tuple[str, ...] | None = None,
) -> Path:
    """``value`` as a path a command may write, or a :class:`ScenarioError` naming ``option``.

    ``inputs`` maps a description ("the scenario", "--trace") to each path the output must not
    be; ``formats`` are the suffixes allowed (None: any).
    """
    path = Path(value)
    for what, other in inputs.items():
        if other is not None and _same_file(path, Path(other)):
            raise ScenarioError(option, f"{path} is {what}; choose another file")
    if path.is_dir():
        raise ScenarioError(option, f"{path} is a folder, expected a file")
    if formats is not None:
        suffix = path.suffix.lower().removeprefix(".")
        if suffix not in formats:
            got = f"'.{suffix}'" if suffix else "no suffix"
            raise ScenarioError(
                option, f"expected a file name ending in .{', .'.join(formats)}; got {got}"
            )
    folder = path.parent
    if not folder.is_dir():
        raise ScenarioError(option, f"no such folder: {folder}")
    if path.exists() and not path.is_file():  # a device or a FIFO: written in place
        if not os.access(path, os.W_OK):
            raise ScenarioError(option, f"cannot write {path}: permission denied")
        return path
    try:  # the real test: can a file be made there (read-only mounts, /proc, permissions)?
        handle, probe = tempfile.mkstemp(dir=folder, prefix=f".{path.name}.", suffix=".tmp")
        os.close(handle)
        os.unlink(probe)
    except OSError as exc:
        # /proc answers "No such file" to a new file, also beside one that exists: say it is
        # the folder that refuses (an output is written beside its path, then renamed).
        why = "" if path.exists() else f" ({exc.strerror})"
        raise ScenarioError(
            option,
            f"cannot write {path}: {folder} takes no new file, and outputs are written "
            f"beside their path, then renamed{why}",
        ) from None
    return path


def _same_file(a: Path, b: Path) -> bool:
    """Whether ``a`` and ``b`` name one file: the same resolved path, or the same inode."""
    try:
        if a.resolve() == b.resolve():
            return True
        return a.exists() and b.exists() and os.path.samefile(a, b)
    except OSError:
        return False


class AtomicOutput:
    """A file being written: a temporary file beside ``path`` until :meth:`commit`.

    ``file`` is the open file (text, or binary with ``binary=True``). :meth:`commit` closes it
    and moves it onto ``path``; :meth:`discard` closes and deletes it. As a context manager it
    commits on success and discards on an exception.
    """

    def __init__(self, path: str | Path, *, binary: bool = False, newline: str | None = None):
        self.path = Path(path)
        mode = "wb" if binary else "w"
        encoding = None if binary else "utf-8"
        self._temp: Path | None = None
        if self.path.exists() and not stat.S_ISREG(self.path.stat().st_mode):
            self.file: IO[Any] = self.path.open(mode, encoding=encoding, newline=newline)
            return
        handle, name = tempfile.mkstemp(
            dir=self.path.parent, prefix=f".{self.path.name}.", suffix=".tmp"
        )
        self._temp = Path(name)
        try:
            self.file = os.fdopen(handle, mode, encoding=encoding, newline=newline)
        except BaseException:
            os.close(handle)
            self._temp.unlink()
            raise

    def commit(self) -> None:
        """Close the file and put it in place (an error leaves the old file untouched)."""
        try:
            self.file.close()
            if self._temp is not None:
                with contextlib.suppress(OSError):  # keep the umask's mode, as open() would
                    umask = os.umask(0)
                    os.umask(umask)
                    os.chmod(self._temp, 0o666 & ~umask)
                os.replace(self._temp, self.path)
                self._temp = None
        finally:
            self.discard()

    def discard(self) -> None:
        """Close the file and delete it (nothing happens to ``path``)."""
        with contextlib.suppress(OSError):
            self.file.close()
        if self._temp is not None:
            self._temp.unlink(missing_ok=True)
            self._temp = None

    def __enter__(self) -> IO[Any]:
        return self.file

    def __exit__(self, exc_type: type[BaseException] | None, *_: object) -> None:
        if exc_type is None:
            self.commit()
        else:
            self.discard()


def save_figure(fig: Any, path: str | Path, *, dpi: int = 110) -> Path:
    """Save a matplotlib figure to ``path`` atomically, in the format its suffix names."""
    out = Path(path)
    with AtomicOutput(out, binary=True) as handle:
        fig.savefig(handle, format=out.suffix.lower().removeprefix("."), dpi=dpi)
    return out
