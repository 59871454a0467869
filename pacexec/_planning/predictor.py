"""Predicting the improvement of expanding an open node (docs/model.md, section 4).

The learned data set holds, for nodes met while solving planning problems, the features
(dC_ub, sigma^2) and the actual one-step improvement of expanding the node, split into sets by
p(b) in bins of width 0.1. :class:`KnnPredictor` standardises the features of each set (its own
mean and standard deviation), finds the k = 5 nearest stored nodes of the set that p(b) selects
with :class:`scipy.spatial.cKDTree`, and averages their improvements.

Choices made where docs/model.md leaves room:

- Predictions are clipped to [0, dC_ub] of the queried node (the improvement of an expansion is
  never negative, and dC_ub bounds it), so a candidate's dC lies in [0, sum reach x dC_ub].
- p(b) = 1 falls in the last bin; a set with fewer than k nodes uses all it has; a query whose
  set is empty uses the nearest non-empty set (by bin index, the lower on a tie).
- :meth:`KnnPredictor.prediction_bound` is a cheap upper bound of :meth:`KnnPredictor.predict`
  (never below it, elementwise), so that a caller may skip the queries whose outcome a bound
  already decides. Per set, the standardised features are covered by a grid of cells; a
  cell's bound is the mean of the k largest improvements within D_k(c) + 2h of its centre c
  (D_k(c) the distance of c's k-th neighbour, h the cell's half-diagonal): every query q in the
  cell has its k neighbours within D_k(q) <= D_k(c) + h of q, so within that ball, and the
  mean of any k improvements of the ball is at most the mean of its k largest. Queries off
  the grid take the set's k largest. A small margin covers rounding.
- The file format is a compressed ``.npz`` of float32 arrays ``dc_ub``, ``sigma2``, ``p``,
  ``improvement`` and a JSON ``header`` (format name, :data:`FORMAT_VERSION`, the generating
  parameters and the node count).
"""

from __future__ import annotations

import json
import zipfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree

from .._errors import DataSetError

__all__ = [
    "DEFAULT_DATASET",
    "FORMAT_NAME",
    "FORMAT_VERSION",
    "N_P_BINS",
    "BoundedPredictor",
    "DataSet",
    "ImprovementPredictor",
    "KnnPredictor",
    "UpperBoundPredictor",
    "p_bin",
    "shipped_dataset_path",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

#: Name written into every data set's header.
FORMAT_NAME = "pacexec-improvement-data"
#: Version of the file format; loading refuses any other.
FORMAT_VERSION = 1
#: Number of p(b) sets (bins of width 0.1 on [0, 1]).
N_P_BINS = 10
#: File name of the shipped data set inside the package's ``data`` folder.
DEFAULT_DATASET = "improvement.npz"
_ARRAYS = ("dc_ub", "sigma2", "p", "improvement")
#: The most nodes a data set file may hold (the shipped one: about 21,000); checked against the
#: sizes its archive declares before anything is decompressed.
MAX_NODES = 2_000_000
#: The most bytes the archive's members may expand to: every array as float64, and a header.
_MAX_EXPANDED = len(_ARRAYS) * MAX_NODES * 8 + 1_000_000
#: Cells per axis of the grid over which :meth:`KnnPredictor.prediction_bound` is tabulated.
BOUND_CELLS = 48
#: Relative margin of the bound's radii and values (covers rounding, far above it).
_BOUND_MARGIN = 1e-9


def p_bin(p: ArrayLike) -> IntArray:
    """The p(b) set of each probability: floor(10 p), with p = 1 in the last set."""
    idx = np.floor(np.asarray(p, dtype=np.float64) * N_P_BINS)
    return np.asarray(np.clip(np.nan_to_num(idx), 0, N_P_BINS - 1), dtype=np.intp)


@runtime_checkable
class ImprovementPredictor(Protocol):
    """Predicts the improvement of expanding open nodes from their features (vectorised)."""

    def predict(self, dc_ub: FloatArray, sigma2: FloatArray, p: FloatArray) -> FloatArray:
        """One predicted improvement [s] per node, within [0, dc_ub]."""
        ...


@runtime_checkable
class BoundedPredictor(ImprovementPredictor, Protocol):
    """A predictor that also gives a cheap upper bound of its predictions."""

    def prediction_bound(self, dc_ub: FloatArray, sigma2: FloatArray, p: FloatArray) -> FloatArray:
        """Per node, a value never below :meth:`predict`'s (same arguments), within [0, dc_ub]."""
        ...


@dataclass(frozen=True, slots=True)
class UpperBoundPredictor:
    """Predicts ``fraction`` x dC_ub: with 1.0 an admissible bound, so no candidate that could
    still win is ever dropped (branch and bound); used for tests and the exhaustion study."""

    fraction: float = 1.0

    def predict(self, dc_ub: FloatArray, sigma2: FloatArray, p: FloatArray) -> FloatArray:
        return np.asarray(np.maximum(dc_ub, 0.0) * self.fraction, dtype=np.float64)

    def prediction_bound(self, dc_ub: FloatArray, sigma2: FloatArray, p: FloatArray) -> FloatArray:
        """The prediction itself (it is cheap)."""
        return self.predict(dc_ub, sigma2, p)


@dataclass(frozen=True, slots=True, eq=False)
class DataSet:
    """Learned nodes: features, p(b) and actual improvement, with the generating parameters."""

    dc_ub: FloatArray
    sigma2: FloatArray
    p: FloatArray
    improvement: FloatArray
    params: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        sizes = {name: np.shape(getattr(self, name)) for name in _ARRAYS}
        if len(set(sizes.values())) != 1 or len(next(iter(sizes.values()))) != 1:
            raise DataSetError(f"the data set's arrays must be 1-D of one length; got {sizes}")
        for name in _ARRAYS:
            if not np.all(np.isfinite(getattr(self, name))):
                raise DataSetError(f"the data set's {name!r} holds non-finite values")

    def __len__(self) -> int:
        return int(self.dc_ub.size)

    def subset(self, which: IntArray | NDArray[np.bool_]) -> DataSet:
        """The nodes selected by ``which`` (an index or a mask), same parameters."""
        return DataSet(
            self.dc_ub[which],
            self.sigma2[which],
            self.p[which],
            self.improvement[which],
            dict(self.params),
        )

    @staticmethod
    def concat(parts: list[DataSet], params: Mapping[str, Any]) -> DataSet:
        """All nodes of ``parts`` in order, with ``params``."""
        cat = [
            np.concatenate([np.asarray(getattr(d, name), dtype=np.float64) for d in parts])
            if parts
            else np.empty(0)
            for name in _ARRAYS
        ]
        return DataSet(cat[0], cat[1], cat[2], cat[3], dict(params))

    # -- files -----------------------------------------------------------------------------

    def save(self, path: Path | str) -> None:
        """Write a compressed ``.npz`` (float32 arrays and a JSON header)."""
        header = {
            "format": FORMAT_NAME,
            "format_version": FORMAT_VERSION,
            "n_nodes": len(self),
            "params": dict(self.params),
        }
        arrays: dict[str, Any] = {
            name: np.asarray(getattr(self, name), dtype=np.float32) for name in _ARRAYS
        }
        arrays["header"] = np.array(json.dumps(header, sort_keys=True))
        with open(path, "wb") as fh:
            np.savez_compressed(fh, **arrays)

    @classmethod
    def load(cls, path: Path | str, *, expected: Mapping[str, Any] | None = None) -> DataSet:
        """Read a data set; raise :class:`~pacexec.DataSetError` if it is missing, corrupt, of
        another format version, or (with ``expected``) made with other parameters."""
        where = str(path)
        hint = "make one with `python -m pacexec learn --out FILE`"
        try:
            _check_expanded_size(path, where)
            with np.load(path, allow_pickle=False) as npz:
                contents = {name: npz[name] for name in npz.files}
        except FileNotFoundError:
            raise DataSetError(f"no learned data set at {where}; {hint}") from None
        except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
            raise DataSetError(f"{where} is not a readable data set ({exc}); {hint}") from None
        missing = [name for name in ("header", *_ARRAYS) if name not in contents]
        if missing:
            raise DataSetError(f"{where} is corrupt: it lacks {missing}; {hint}")
        try:
            header = json.loads(str(contents["header"]))
        except json.JSONDecodeError as exc:
            raise DataSetError(f"{where} is corrupt: its header is not JSON ({exc})") from None
        if not isinstance(header, dict) or header.get("format") != FORMAT_NAME:
            raise DataSetError(f"{where} is not a {FORMAT_NAME} file; {hint}")
        version = header.get("format_version")
        if version != FORMAT_VERSION:
            raise DataSetError(
                f"{where} has format version {version!r}; this pacexec reads version "
                f"{FORMAT_VERSION}; {hint}"
            )
        params = header.get("params")
        if not isinstance(params, dict):
            raise DataSetError(f"{where} is corrupt: its header has no parameters")
        arrays = [np.asarray(contents[name], dtype=np.float64) for name in _ARRAYS]
        if any(a.shape != (header.get("n_nodes"),) for a in arrays):
            raise DataSetError(
                f"{where} is corrupt: the header says {header.get('n_nodes')!r} nodes, the "
                f"arrays have shapes {[a.shape for a in arrays]}"
            )
        if header.get("n_nodes") == 0:
            raise DataSetError(f"{where} holds no nodes; {hint}")
        if expected is not None:
            want = json.loads(json.dumps(dict(expected)))  # tuples -> lists, as stored
            diff = sorted(k for k in set(want) | set(params) if want.get(k) != params.get(k))
            if diff:
                shown = ", ".join(
                    f"{k}: file {params.get(k)!r}, expected {want.get(k)!r}" for k in diff
                )
                raise DataSetError(
                    f"{where} was made with other parameters ({shown}); regenerate it: {hint}"
                )
        return cls(arrays[0], arrays[1], arrays[2], arrays[3], params)


def _check_expanded_size(path: Path | str, where: str) -> None:
    """DataSetError if the archive's members would expand beyond :data:`MAX_NODES` nodes.

    A few MB of zeros compress to 300 million elements (2.4 GB once read as float64). The zip
    directory declares each member's size, and zipfile reads no more than that, so the check
    costs nothing and bounds the memory of the load that follows.
    """
    try:
        with zipfile.ZipFile(path) as archive:
            expanded = sum(info.file_size for info in archive.infolist())
    except zipfile.BadZipFile:
        return  # np.load says what is wrong with it
    if expanded > _MAX_EXPANDED:
        raise DataSetError(
            f"{where} expands to {expanded:,} bytes; expected at most {_MAX_EXPANDED:,} "
            f"({MAX_NODES:,} nodes)"
        )


class KnnPredictor:
    """k-nearest-neighbour improvement predictor over a :class:`DataSet` (see module doc)."""

    def __init__(self, data: DataSet, *, k: int = 5) -> None:
        if k < 1:
            raise ValueError(f"k must be at least 1; got {k}")
        if len(data) == 0:
            raise DataSetError("the data set holds no nodes")
        self.data = data
        self.k = k
        bins = p_bin(data.p)
        self._sets: list[tuple[cKDTree, FloatArray, FloatArray, FloatArray] | None] = []
        for b in range(N_P_BINS):
            rows = np.flatnonzero(bins == b)
            if rows.size == 0:
                self._sets.append(None)
                continue
            feats = np.column_stack([data.dc_ub[rows], data.sigma2[rows]])
            mean = feats.mean(axis=0)
            std = feats.std(axis=0)
            std = np.where(std > 0.0, std, 1.0)
            tree = cKDTree((feats - mean) / std)
            self._sets.append((tree, mean, std, np.asarray(data.improvement[rows])))
        filled = [b for b in range(N_P_BINS) if self._sets[b] is not None]
        #: For each p(b) set, the set actually queried (itself, or the nearest non-empty one).
        self.set_for_bin: tuple[int, ...] = tuple(
            min(filled, key=lambda f: (abs(f - b), f)) for b in range(N_P_BINS)
        )
        #: The tables of :meth:`prediction_bound` (made on first use).
        self._bounds: _BoundGrid | None = None

    def predict(self, dc_ub: FloatArray, sigma2: FloatArray, p: FloatArray) -> FloatArray:
        dc = np.asarray(dc_ub, dtype=np.float64)
        s2 = np.asarray(sigma2, dtype=np.float64)
        out = np.zeros(dc.shape)
        bins = p_bin(p)
        for b in np.unique(bins):
            rows = np.flatnonzero(bins == b)
            entry = self._sets[self.set_for_bin[int(b)]]
            assert entry is not None
            tree, mean, std, target = entry
            q = (np.column_stack([dc[rows], s2[rows]]) - mean) / std
            k = min(self.k, target.size)
            _, idx = tree.query(q, k=k)
            idx = np.asarray(idx).reshape(rows.size, k)
            out[rows] = target[idx].mean(axis=1)
        return np.asarray(np.clip(out, 0.0, np.maximum(dc, 0.0)), dtype=np.float64)

    def prediction_bound(self, dc_ub: FloatArray, sigma2: FloatArray, p: FloatArray) -> FloatArray:
        """An upper bound of :meth:`predict` (see the module docstring), in [0, dc_ub]. A
        subclass whose :meth:`predict` predicts otherwise must bound it itself."""
        dc = np.asarray(dc_ub, dtype=np.float64)
        s2 = np.asarray(sigma2, dtype=np.float64)
        grid = self._bound_grid()
        sets = grid.set_of_bin[p_bin(p)]
        # the cell of each query (standardised as predict does, up to rounding, which the
        # margin covers); -1 and BOUND_CELLS are the border off the grid (NaN too)
        side = BOUND_CELLS + 2
        flat = sets * (side * side)
        for axis, feature in enumerate((dc, s2)):
            c = np.floor(feature * grid.scale[sets, axis] + grid.shift[sets, axis])
            c = np.fmin(np.fmax(c, -1.0), float(BOUND_CELLS))
            flat += (c + 1.0).astype(np.intp) * (side if axis == 0 else 1)
        out = grid.value.ravel()[flat]
        return np.asarray(np.clip(out, 0.0, np.maximum(dc, 0.0)), dtype=np.float64)

    def _bound_grid(self) -> _BoundGrid:
        if self._bounds is None:
            self._bounds = _BoundGrid.of(self._sets, self.set_for_bin, self.k)
        return self._bounds


@dataclass(frozen=True, slots=True)
class _BoundGrid:
    """The bound tables of all sets, stacked (see :class:`_BoundTable`): a feature x of set s
    lies in cell floor(x scale[s] + shift[s]) of its axis; value[s] has a border of one cell
    all round (index 0 and BOUND_CELLS + 1) holding the bound off the grid."""

    set_of_bin: IntArray  # (N_P_BINS,) the set each p(b) bin queries
    scale: FloatArray  # (N_P_BINS, 2)
    shift: FloatArray  # (N_P_BINS, 2)
    value: FloatArray  # (N_P_BINS, BOUND_CELLS + 2, BOUND_CELLS + 2)

    @classmethod
    def of(
        cls,
        sets: list[tuple[cKDTree, FloatArray, FloatArray, FloatArray] | None],
        set_for_bin: tuple[int, ...],
        k: int,
    ) -> _BoundGrid:
        side = BOUND_CELLS + 2
        scale = np.ones((N_P_BINS, 2))
        shift = np.zeros((N_P_BINS, 2))
        value = np.zeros((N_P_BINS, side, side))
        for s, entry in enumerate(sets):
            if entry is None:  # never queried (set_for_bin avoids it)
                continue
            tree, mean, std, target = entry
            table = _BoundTable.of(
                tree, target, min(k, target.size), float(np.max(np.abs(mean / std)))
            )
            # (x - mean) / std in cell units: ((x - mean) / std - lo) / step
            scale[s] = 1.0 / (std * table.step)
            shift[s] = -(mean / std + table.lo) / table.step
            value[s] = table.outside
            value[s, 1:-1, 1:-1] = table.value
        return cls(np.asarray(set_for_bin, dtype=np.intp), scale, shift, value)


@dataclass(frozen=True, slots=True)
class _BoundTable:
    """One set's grid of bounds: cell (i, j) covers lo + (i, j) * step + [0, step)."""

    lo: FloatArray  # (2,) in standardised features
    step: FloatArray  # (2,)
    value: FloatArray  # (BOUND_CELLS, BOUND_CELLS)
    outside: float  # the bound off the grid: the mean of the set's k largest

    @classmethod
    def of(cls, tree: cKDTree, target: FloatArray, k: int, offset: float) -> _BoundTable:
        """The table of a set's ``tree`` (standardised features) and improvements ``target``,
        ``offset`` the largest |mean / std| of the standardisation (the rounding of a query's
        cell grows with it)."""
        pts = np.asarray(tree.data, dtype=np.float64)
        lo = pts.min(axis=0)
        span = pts.max(axis=0) - lo
        step = np.where(span > 0.0, span, 1.0) / BOUND_CELLS
        mid = (np.arange(BOUND_CELLS) + 0.5)[:, None] * step + lo  # (cells, 2)
        centre = np.column_stack(
            [np.repeat(mid[:, 0], BOUND_CELLS), np.tile(mid[:, 1], BOUND_CELLS)]
        )
        half_diag = 0.5 * float(np.hypot(step[0], step[1]))
        dist, _ = tree.query(centre, k=k)
        d_k = np.asarray(dist).reshape(centre.shape[0], k)[:, -1]
        reach = 1.0 + abs(offset) + float(np.max(np.abs(pts)))
        radius = (d_k + 2.0 * half_diag) * (1.0 + _BOUND_MARGIN) + _BOUND_MARGIN * reach
        balls = tree.query_ball_point(centre, radius)
        sizes = np.fromiter((len(b) for b in balls), dtype=np.intp, count=len(balls))
        members = np.concatenate([np.asarray(b, dtype=np.intp) for b in balls])
        cell = np.repeat(np.arange(len(balls), dtype=np.intp), sizes)
        order = np.lexsort((-target[members], cell))  # per cell, largest improvement first
        rank = np.arange(order.size) - (np.cumsum(sizes) - sizes)[cell[order]]
        top = order[rank < k]
        mean_top = np.bincount(cell[top], weights=target[members[top]], minlength=len(balls)) / k
        largest = float(np.sort(target)[-k:].mean())
        # a margin far above the rounding of a mean of k improvements (summed in any order)
        margin = _BOUND_MARGIN * (float(np.max(np.abs(target))) + 1.0)
        return cls(
            lo=lo,
            step=step,
            value=(mean_top + margin).reshape(BOUND_CELLS, BOUND_CELLS),
            outside=largest + margin,
        )


def shipped_dataset_path() -> Path:
    """Path of the data set shipped in ``pacexec/data``."""
    return Path(str(resources.files("pacexec") / "data" / DEFAULT_DATASET))
