"""Specification of the improvement predictor and its data set (model page, section 4)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import pacexec
from pacexec._errors import DataSetError
from pacexec._planning import (
    DataSet,
    ImprovementPredictor,
    KnnPredictor,
    UpperBoundPredictor,
    default_predictor,
)
from pacexec._planning.learning.learn import DEFAULT_GRID
from pacexec._planning.predictor import FORMAT_VERSION, p_bin, shipped_dataset_path

from .predictor_support import random_data


def brute_force(data: DataSet, dc: float, s2: float, p: float, k: int) -> float:
    """Average improvement of the k nearest nodes of p's set, features standardised per set."""
    rows = np.flatnonzero(p_bin(data.p) == p_bin(p))
    feats = np.column_stack([data.dc_ub[rows], data.sigma2[rows]])
    mean, std = feats.mean(axis=0), feats.std(axis=0)
    dist = np.sqrt((((feats - mean) / std - (np.array([dc, s2]) - mean) / std) ** 2).sum(axis=1))
    nearest = rows[np.argsort(dist)[:k]]
    return float(min(max(data.improvement[nearest].mean(), 0.0), dc))


class TestKnnPredictor:
    @pytest.mark.parametrize("k", [1, 3, 5, 10])
    def test_predictions_equal_a_brute_force_nearest_neighbour_search(self, k: int) -> None:
        rng = np.random.default_rng(42)
        data = random_data(rng, 3000)
        query = random_data(rng, 200)
        got = KnnPredictor(data, k=k).predict(query.dc_ub, query.sigma2, query.p)
        want = [
            brute_force(data, d, s, p, k)
            for d, s, p in zip(query.dc_ub, query.sigma2, query.p, strict=True)
        ]
        assert got == pytest.approx(want, rel=1e-12, abs=1e-12)

    def test_the_default_k_is_five(self) -> None:
        data = random_data(np.random.default_rng(1), 500)
        assert KnnPredictor(data).k == 5

    def test_predictions_are_clipped_to_zero_and_the_nodes_bound(self) -> None:
        rng = np.random.default_rng(3)
        data = random_data(rng, 400)
        data = DataSet(data.dc_ub, data.sigma2, data.p, data.improvement + 100.0)
        pred = KnnPredictor(data).predict(
            np.array([0.5, 2.0]), np.array([0.01, 0.01]), np.array([0.5, 0.5])
        )
        assert pred.tolist() == [0.5, 2.0]
        negative = DataSet(data.dc_ub, data.sigma2, data.p, -data.improvement)
        assert KnnPredictor(negative).predict(
            np.array([3.0]), np.array([0.01]), np.array([0.5])
        ).tolist() == [0.0]

    def test_a_query_whose_set_is_empty_uses_the_nearest_filled_set(self) -> None:
        data = random_data(np.random.default_rng(5), 300, p_range=(0.3, 0.5))
        predictor = KnnPredictor(data)
        assert predictor.set_for_bin == (3, 3, 3, 3, 4, 4, 4, 4, 4, 4)
        q = (np.array([1.0]), np.array([0.01]))
        assert predictor.predict(*q, np.array([0.95])) == pytest.approx(
            predictor.predict(*q, np.array([0.45]))
        )

    def test_a_set_smaller_than_k_uses_all_its_nodes(self) -> None:
        data = DataSet(
            np.array([1.0, 2.0, 3.0]),
            np.array([0.01, 0.02, 0.03]),
            np.array([0.5] * 3),
            np.array([0.1, 0.2, 0.6]),
        )
        pred = KnnPredictor(data, k=5).predict(np.array([9.0]), np.array([0.0]), np.array([0.5]))
        assert pred == pytest.approx([0.3])

    def test_p_bins_have_width_one_tenth_and_p_one_is_in_the_last(self) -> None:
        assert p_bin(np.array([0.0, 0.0999, 0.1, 0.55, 0.9999, 1.0])).tolist() == [
            0,
            0,
            1,
            5,
            9,
            9,
        ]

    def test_the_upper_bound_predictor_predicts_the_bound(self) -> None:
        pred = UpperBoundPredictor().predict(np.array([1.5, -1.0]), np.zeros(2), np.zeros(2))
        assert pred.tolist() == [1.5, 0.0]
        assert isinstance(UpperBoundPredictor(), ImprovementPredictor)

    def test_k_below_one_and_empty_data_are_refused(self) -> None:
        data = random_data(np.random.default_rng(0), 10)
        with pytest.raises(ValueError, match="k must be at least 1"):
            KnnPredictor(data, k=0)
        with pytest.raises(DataSetError, match="no nodes"):
            KnnPredictor(data.subset(np.zeros(10, dtype=bool)))


class TestDataSetFiles:
    def test_a_saved_data_set_loads_back_with_its_parameters(self, tmp_path: Path) -> None:
        data = random_data(np.random.default_rng(9), 100)
        path = tmp_path / "d.npz"
        data.save(path)
        back = DataSet.load(path, expected={"source": "test"})
        assert back.params == {"source": "test"}
        assert back.dc_ub == pytest.approx(data.dc_ub, rel=1e-6)  # stored as float32
        assert len(back) == 100

    def test_a_missing_file_says_how_to_make_one(self, tmp_path: Path) -> None:
        with pytest.raises(DataSetError, match=r"no learned data set at .*pacexec learn --out"):
            DataSet.load(tmp_path / "absent.npz")

    def test_a_file_that_is_not_a_data_set_is_refused(self, tmp_path: Path) -> None:
        path = tmp_path / "junk.npz"
        path.write_bytes(b"this is not a zip file")
        with pytest.raises(DataSetError, match="not a readable data set"):
            DataSet.load(path)

    def test_a_file_without_its_arrays_is_refused(self, tmp_path: Path) -> None:
        path = tmp_path / "partial.npz"
        np.savez(path, header=np.array("{}"))
        with pytest.raises(DataSetError, match=r"corrupt: it lacks \['dc_ub'"):
            DataSet.load(path)

    def test_another_format_version_is_refused(self, tmp_path: Path) -> None:
        path = tmp_path / "old.npz"
        random_data(np.random.default_rng(9), 10).save(path)
        with np.load(path) as npz:
            header = json.loads(str(npz["header"]))
            arrays = {n: npz[n] for n in npz.files if n != "header"}
        header["format_version"] = FORMAT_VERSION + 1
        np.savez(path, header=np.array(json.dumps(header)), **arrays)
        with pytest.raises(DataSetError, match=f"format version {FORMAT_VERSION + 1}"):
            DataSet.load(path)

    def test_a_node_count_that_disagrees_with_the_arrays_is_refused(self, tmp_path: Path) -> None:
        path = tmp_path / "short.npz"
        random_data(np.random.default_rng(9), 10).save(path)
        with np.load(path) as npz:
            arrays = {n: npz[n] for n in npz.files}
        arrays["p"] = arrays["p"][:5]
        np.savez(path, **arrays)
        with pytest.raises(DataSetError, match="the header says 10 nodes"):
            DataSet.load(path)

    def test_other_generating_parameters_are_refused(self, tmp_path: Path) -> None:
        path = tmp_path / "d.npz"
        random_data(np.random.default_rng(9), 10).save(path)
        with pytest.raises(DataSetError, match="source: file 'test', expected 'other'"):
            DataSet.load(path, expected={"source": "other"})


class TestShippedDataSet:
    def test_the_shipped_data_set_lies_inside_the_package_and_is_small(self) -> None:
        path = shipped_dataset_path()
        assert path.is_file()
        assert Path(pacexec.__file__).parent in path.parents
        assert path.stat().st_size < 400_000

    def test_the_shipped_data_set_matches_the_default_learning_grid(self) -> None:
        data = DataSet.load(shipped_dataset_path(), expected=DEFAULT_GRID.to_dict())
        counts = np.bincount(p_bin(data.p), minlength=10)
        assert np.all(counts > 100)
        assert np.all(data.improvement >= 0.0)

    def test_the_default_predictor_predicts_within_the_bounds(self) -> None:
        rng = np.random.default_rng(0)
        dc = rng.uniform(0.0, 20.0, 100)
        pred = default_predictor().predict(dc, rng.uniform(1e-4, 0.04, 100), rng.uniform(0, 1, 100))
        assert np.all((pred >= 0.0) & (pred <= dc))
        assert pred.sum() > 0.0
