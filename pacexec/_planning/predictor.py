"""Predicting the improvement of expanding an open node (model page, section 4).

The learned data set holds, for nodes met while solving planning problems, the features
(dC_ub, sigma^2) and the actual one-step improvement of expanding the node, split into sets by
p(b) in bins of width 0.1. :class:`KnnPredictor` standardises the features of each set (its own
mean and standard deviation), finds the k = 5 nearest stored nodes of the set that p(b) selects
with :class:`scipy.spatial.cKDTree`, and averages their improvements.

Choices made where the model page leaves room:

- Predictions are clipped to [0, dC_ub] of the queried node (the improvement of an expansion is
  never negative, and dC_ub bounds it), so a candidate's dC lies in [0, sum reach x dC_ub].
- p(b) = 1 falls in the last bin; a set with fewer than k nodes uses all it has; a query whose
  set is empty uses the nearest non-empty set (by bin index, the lower on a tie).
- The file format is a compressed ``.npz`` of float32 arrays ``dc_ub``, ``sigma2``, ``p``,
  ``improvement`` and a JSON ``header`` (format name, :data:`FORMAT_VERSION`, the generating
  parameters and the node count).
"""

from __future__ import annotations

import json
import zipfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree

from .._errors import DataSetError
from .learn_grid import DEFAULT_GRID

__all__ = [
    "DEFAULT_DATASET",
    "FORMAT_NAME",
    "FORMAT_VERSION",
    "N_P_BINS",
    "DataSet",
    "ImprovementPredictor",
    "KnnPredictor",
    "UpperBoundPredictor",
    "default_predictor",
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


@dataclass(frozen=True, slots=True)
class UpperBoundPredictor:
    """Predicts ``fraction`` x dC_ub: with 1.0 an admissible bound, so no candidate that could
    still win is ever dropped (branch and bound); used for tests and the exhaustion study."""

    fraction: float = 1.0

    def predict(self, dc_ub: FloatArray, sigma2: FloatArray, p: FloatArray) -> FloatArray:
        return np.asarray(np.maximum(dc_ub, 0.0) * self.fraction, dtype=np.float64)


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


def shipped_dataset_path() -> Path:
    """Path of the data set shipped in ``pacexec/data``."""
    return Path(str(resources.files("pacexec") / "data" / DEFAULT_DATASET))


@lru_cache(maxsize=1)
def default_predictor() -> KnnPredictor:
    """The predictor over the shipped data set (loaded once, checked against the defaults)."""
    return KnnPredictor(DataSet.load(shipped_dataset_path(), expected=DEFAULT_GRID.to_dict()))
