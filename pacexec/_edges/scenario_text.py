"""Scenario text: reading a file to its size limit (a pipe too), and YAML 1.2's numbers.

Split out of :mod:`.scenario`, which validates what is read here: the loader refuses what
YAML 1.1 would read as another number, duplicate keys, and documents too large or too deep.
"""

from __future__ import annotations

import io
import os
import re
import select
import stat
import sys
from collections.abc import Hashable
from pathlib import Path
from typing import Any, NoReturn, TextIO

import yaml

from .._errors import excerpt

__all__ = ["MAX_DEPTH", "MAX_DOCUMENT", "MAX_VALUES", "load_yaml", "read_bounded"]


# -- YAML ----------------------------------------------------------------------------------


#: The longest scenario document read [characters]; the shipped ones are about 1,000.
MAX_DOCUMENT = 100_000
#: The most values (scalars, lists, mappings) a document may hold with its aliases expanded.
MAX_VALUES = 10_000
#: The deepest nesting of lists and mappings a document may have.
MAX_DEPTH = 20


class _TooBig(yaml.MarkedYAMLError):
    """A document beyond :data:`MAX_VALUES` or :data:`MAX_DEPTH` (refused before it is built)."""


_TOO_DEEP = f"nested deeper than {MAX_DEPTH} levels; expected at most {MAX_DEPTH}"
_TOO_MANY = (
    f"the document holds more than {MAX_VALUES:,} values once its aliases are expanded; "
    f"expected at most {MAX_VALUES:,}"
)


class _Loader(yaml.SafeLoader):
    """A safe loader that refuses duplicate keys (PyYAML silently keeps the last one).

    It stops at :data:`MAX_DEPTH` levels of nesting while composing: PyYAML's scanner takes
    time quadratic in the depth of ``[[[...`` (two seconds at 2,000 levels), and its composer
    recursion would end in a RecursionError.
    """

    _depth = 0

    def compose_node(self, parent: yaml.Node | None, index: int) -> yaml.Node | None:
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                mark = self.peek_event().start_mark  # type: ignore[no-untyped-call]
                raise _TooBig(None, None, _TOO_DEEP, mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


_MERGE_TAG = "tag:yaml.org,2002:merge"


def _mapping_without_duplicates(loader: _Loader, node: yaml.MappingNode) -> dict[Any, Any]:
    """A mapping whose own keys are distinct; merge keys (``<<: *base``) are merged first, so
    that its own keys override the merged ones, as YAML says."""
    seen: set[Any] = set()
    for key_node, _value in node.value:
        if key_node.tag == _MERGE_TAG:
            continue
        key = loader.construct_object(key_node, deep=True)
        if not isinstance(key, Hashable):
            raise yaml.constructor.ConstructorError(
                None, None, f"expected a name as a key, got a {type(key).__name__}",
                key_node.start_mark,
            )  # fmt: skip
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {excerpt(key)}", key_node.start_mark
            )
        seen.add(key)
    return loader.construct_mapping(node, deep=True)


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping_without_duplicates)

# Numbers are read as YAML 1.2 reads them (PyYAML reads YAML 1.1). The forms whose meaning
# differs between the two are refused rather than read one way: a leading zero (017: octal 15
# in 1.1, 17 in 1.2), base 60 (1:30: 90 in 1.1, a string in 1.2) and 0b1 (1 in 1.1, a string
# in 1.2). 1.2's own forms read as 1.2 says: 0o17 (15), 0x1f, +.5, 1e-4 (an exponent without
# a dot, a string in 1.1). Digit groups (1_000) stay numbers, as in 1.1. Booleans likewise:
# true and false (any case 1.2 allows) are booleans; yes, no, on and off (booleans in 1.1,
# strings in 1.2) are refused, so that `detour_now: no` cannot be read either way.
_INT_TAG = "tag:yaml.org,2002:int"
_FLOAT_TAG = "tag:yaml.org,2002:float"
_BOOL_TAG = "tag:yaml.org,2002:bool"
_AMBIGUOUS_TAG = "tag:pacexec,2026:ambiguous-number"
_AMBIGUOUS_BOOL_TAG = "tag:pacexec,2026:ambiguous-boolean"
_Loader.yaml_implicit_resolvers = {
    first: [
        (tag, regexp) for tag, regexp in resolvers if tag not in (_INT_TAG, _FLOAT_TAG, _BOOL_TAG)
    ]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_Loader.add_implicit_resolver(
    _BOOL_TAG, re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF")
)
_Loader.add_implicit_resolver(
    _AMBIGUOUS_BOOL_TAG,
    re.compile(r"^(?:yes|Yes|YES|no|No|NO|on|On|ON|off|Off|OFF)$"),
    list("yYnNoO"),
)
_NUMBER_START = list("-+0123456789.")
_Loader.add_implicit_resolver(
    _AMBIGUOUS_TAG,
    re.compile(
        r"^(?:[-+]?0[0-9_]+|[-+]?0b[0-1_]+|[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+(?:\.[0-9_]*)?)$"
    ),
    _NUMBER_START,
)
_Loader.add_implicit_resolver(
    _INT_TAG,
    re.compile(r"^(?:[-+]?(?:0|[1-9][0-9_]*)|[-+]?0o[0-7_]+|[-+]?0x[0-9a-fA-F_]+)$"),
    _NUMBER_START,
)
_Loader.add_implicit_resolver(
    _FLOAT_TAG,
    re.compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*\.[0-9_]*|\.[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)?
        |[-+]?[0-9][0-9_]*[eE][-+]?[0-9]+
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
        re.VERBOSE,
    ),
    _NUMBER_START,
)


def _ambiguous_number(loader: _Loader, node: yaml.ScalarNode) -> NoReturn:
    value = loader.construct_scalar(node)
    raise yaml.constructor.ConstructorError(
        None, None,
        f"{value!r} means one number in YAML 1.1 and another (or a string) in YAML 1.2, which "
        "scenarios follow; write it plainly (17 rather than 017, 0o17 for octal, 90 rather "
        "than 1:30, 1 rather than 0b1), or quote a string",
        node.start_mark,
    )  # fmt: skip


def _octal_int(loader: _Loader, node: yaml.ScalarNode) -> int:
    """An int, with 1.2's 0o17 (PyYAML's 1.1 constructor reads 0o17 only by luck of int())."""
    value = str(loader.construct_scalar(node)).replace("_", "")
    sign = -1 if value.startswith("-") else 1
    digits = value.lstrip("-+")
    if digits.startswith("0o"):
        return sign * int(digits[2:], 8)
    return int(loader.construct_yaml_int(node))


def _ambiguous_boolean(loader: _Loader, node: yaml.ScalarNode) -> NoReturn:
    value = loader.construct_scalar(node)
    raise yaml.constructor.ConstructorError(
        None, None,
        f"{value!r} is a boolean in YAML 1.1 and a string in YAML 1.2, which scenarios follow; "
        "write true or false, or quote a string",
        node.start_mark,
    )  # fmt: skip


_Loader.add_constructor(_AMBIGUOUS_TAG, _ambiguous_number)
_Loader.add_constructor(_AMBIGUOUS_BOOL_TAG, _ambiguous_boolean)
_Loader.add_constructor(_INT_TAG, _octal_int)


def load_yaml(text: str) -> Any:
    """``yaml.load`` with :class:`_Loader`, refusing a document too big once aliases expand.

    The node graph is measured before any Python object is built: an alias bomb (nine levels
    of nine aliases is 471 bytes and 10^9 values) costs what its nodes cost, not its expansion.
    """
    loader = _Loader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _measure(node, 1, {}, set())
        return loader.construct_document(node)
    finally:
        loader.dispose()


def _measure(node: yaml.Node, depth: int, sizes: dict[int, tuple[int, int]], path: set[int]) -> int:
    """The values under ``node`` (itself included), with aliases expanded; raises _TooBig.

    ``sizes`` memoises (values, height) by node, so shared nodes are measured once; ``path``
    holds the nodes above, so a recursive alias counts nothing here (the constructor says it).
    """
    key = id(node)
    if key in path:
        return 0
    if key not in sizes:
        if depth > MAX_DEPTH:
            raise _TooBig(None, None, _TOO_DEEP, node.start_mark)
        children: list[yaml.Node] = []
        if isinstance(node, yaml.SequenceNode):
            children = node.value
        elif isinstance(node, yaml.MappingNode):
            children = [part for pair in node.value for part in pair]
        path.add(key)
        values, height = 1, 0
        for child in children:
            values += _measure(child, depth + 1, sizes, path)
            height = max(height, sizes.get(id(child), (0, 0))[1])
            if values > MAX_VALUES:
                raise _TooBig(None, None, _TOO_MANY, node.start_mark)
        path.discard(key)
        sizes[key] = (values, height + 1)
    values, height = sizes[key]
    if depth + height - 1 > MAX_DEPTH:  # a shared node met deeper than where it was measured
        raise _TooBig(None, None, _TOO_DEEP, node.start_mark)
    return values


#: The bytes that surely hold more than :data:`MAX_DOCUMENT` characters (UTF-8: 1-4 a character).
_MAX_BYTES = 4 * (MAX_DOCUMENT + 1)


def read_bounded(path: Path, notices: TextIO | None) -> str:
    """The text of ``path``, or more than :data:`MAX_DOCUMENT` characters of it."""
    if stat.S_ISFIFO(path.stat().st_mode):
        data = _read_pipe(path, notices)
    else:
        with path.open("rb") as handle:
            data = handle.read(_MAX_BYTES)
    if len(data) >= _MAX_BYTES:
        return "x" * (MAX_DOCUMENT + 1)  # too long: what it holds is never looked at
    # What Path.read_text does (universal newlines), from the bytes read.
    return io.TextIOWrapper(io.BytesIO(data), encoding="utf-8").read()


def _read_pipe(path: Path, notices: TextIO | None) -> bytes:
    """Up to ``_MAX_BYTES`` of a named pipe; one with no writer yet is said, then awaited.

    Opened without blocking, a pipe reads end-of-file when it has no writer, and raises
    BlockingIOError when it has one that has not written yet. The descriptor stays open while
    waiting, so a writer that comes, writes and goes cannot lose its data.
    """
    descriptor = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    try:
        try:
            first = os.read(descriptor, _MAX_BYTES)
        except BlockingIOError:
            first = None  # a writer, no data yet
        if first == b"":
            print(
                f"pacexec: {path} is a pipe with no writer yet; waiting for one (Ctrl-C to stop)",
                file=notices or sys.stderr,
                flush=True,
            )
            # Readable once a writer has written or come and gone; Ctrl-C interrupts the wait.
            select.select([descriptor], [], [])
            first = os.read(descriptor, _MAX_BYTES)
        os.set_blocking(descriptor, True)
        chunks = [first or b""]
        size = len(chunks[0])
        while size < _MAX_BYTES and (chunk := os.read(descriptor, _MAX_BYTES - size)):
            chunks.append(chunk)
            size += len(chunk)
        return b"".join(chunks)
    finally:
        os.close(descriptor)
