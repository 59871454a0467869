"""The growable row buffers of plan trees: nodes, bin states and alternatives as flat columns.

Split out of :mod:`.forest`: a forest's trees are three tables of rows (open or
expanded nodes, the K bin states of each expanded node, the kept next points of each state);
each column is a view of an amortised growing buffer, so that a step appends in O(rows added).
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, fields
from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray

__all__ = ["AltRows", "NodeRows", "StateRows", "empty_rows", "extend_rows", "root_rows"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
BoolArray = NDArray[np.bool_]


@dataclass(slots=True, weakref_slot=True, eq=False)
class NodeRows:
    """Unknown outcomes (open or expanded), one row per node, in creation order."""

    cand: IntArray  # candidate index
    xi: IntArray  # grid index of the observation that produced the node
    mu: FloatArray  # prior mean (before that observation)
    sigma: FloatArray  # prior sd
    s_post: FloatArray  # posterior sd after it
    d: FloatArray  # (mu - W) / s_post
    r: FloatArray  # s(x) / sigma
    reach: FloatArray  # probability of the path from the root (the alternatives on it chosen)
    f: FloatArray  # F of the node through its K bins
    p_bar: FloatArray
    depth: IntArray
    pred: FloatArray  # predicted one-step improvement (0 when closed by min_reach)
    state0: IntArray  # first of its K states once expanded, else -1
    cost: FloatArray  # backed-up cost (F while open)
    dcp: FloatArray  # predicted improvement of the next step of its subtree
    active: BoolArray  # reachable from the root through live alternatives
    in_sol: BoolArray  # reachable through chosen alternatives (part of the current plan)


@dataclass(slots=True, weakref_slot=True, eq=False)
class StateRows:
    """Bin states of expanded nodes: K consecutive rows per node, bins in ascending z."""

    node: IntArray
    weight: FloatArray  # bin probability given the unknown outcome
    y: FloatArray  # standardised margin of the state's posterior
    f_star: FloatArray  # best plan without a noisy look: x*, or the hallway (always available)
    value: FloatArray  # backed-up cost: min(f_star, q of the live alternatives)
    choice: IntArray  # the chosen alternative's row, or -1 for x*
    dcs: FloatArray  # predicted improvement of the state's next step
    alt0: IntArray  # first of its alternatives (consecutive rows, ascending x)
    n_alt: IntArray


@dataclass(slots=True, weakref_slot=True, eq=False)
class AltRows:
    """Alternatives: kept next observation points (< x*) of a state, each with its subtree."""

    state: IntArray
    action: IntArray  # grid index of the next observation
    const: FloatArray  # q = const + punk * cost(child)
    punk: FloatArray
    child: IntArray  # the node of its unknown outcome
    q: FloatArray
    live: BoolArray  # still in the state's FSS (refined); dead ones are never chosen again


_R = TypeVar("_R", NodeRows, StateRows, AltRows)
#: Buffers behind the rows' columns (the columns are views of their first rows), so that
#: appending a step's rows is amortised O(rows appended).
_BUFFERS: weakref.WeakKeyDictionary[object, dict[str, NDArray[Any]]] = weakref.WeakKeyDictionary()


def _columns(rows: object) -> tuple[str, ...]:
    return tuple(f.name for f in fields(rows))  # type: ignore[arg-type]


def extend_rows(rows: _R, more: _R) -> None:
    """Append the rows of ``more`` to ``rows`` (columns stay views of growing buffers)."""
    bufs = _BUFFERS.setdefault(rows, {})
    for name in _columns(rows):
        old = getattr(rows, name)
        add = getattr(more, name)
        n, m = old.shape[0], add.shape[0]
        buf = bufs.get(name)
        if buf is None or buf.shape[0] < n + m:
            buf = np.empty(max(2 * (n + m), 1024), dtype=old.dtype)
            buf[:n] = old
            bufs[name] = buf
        buf[n : n + m] = add
        setattr(rows, name, buf[: n + m])


def empty_rows(kind: type[_R]) -> _R:
    ints = {
        "cand",
        "xi",
        "depth",
        "state0",
        "node",
        "choice",
        "alt0",
        "n_alt",
        "state",
        "action",
        "child",
    }
    bools = {"active", "in_sol", "live"}
    args: dict[str, NDArray[Any]] = {}
    for f in fields(kind):
        dtype = np.intp if f.name in ints else bool if f.name in bools else np.float64
        args[f.name] = np.empty(0, dtype=dtype)
    return kind(**args)


def root_rows(xi: IntArray, *, pred: FloatArray, f: FloatArray, **columns: FloatArray) -> NodeRows:
    """The root nodes of a forest, one a noisy first look at candidate index ``xi[c]``: open,
    at depth 0, in the plan, their cost their F; ``columns`` are the other float columns."""
    n = xi.size
    return NodeRows(
        cand=np.arange(n, dtype=np.intp),
        xi=xi.copy(),
        f=f,
        depth=np.zeros(n, dtype=np.intp),
        pred=pred,
        state0=np.full(n, -1, dtype=np.intp),
        cost=f.copy(),
        dcp=pred.copy(),
        active=np.ones(n, dtype=bool),
        in_sol=np.ones(n, dtype=bool),
        **columns,
    )
