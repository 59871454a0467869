"""The predictor pacexec ships: the learned data set in ``pacexec/data``, checked on load."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..predictor import DataSet, KnnPredictor, shipped_dataset_path
from .grid import DEFAULT_GRID

__all__ = ["default_predictor"]


@lru_cache(maxsize=1)
def default_predictor() -> KnnPredictor:
    """The predictor over the shipped data set (loaded once, checked against the defaults),
    its :meth:`~KnnPredictor.prediction_bound` tables made at once (other predictors make them
    on first use)."""
    predictor = KnnPredictor(DataSet.load(shipped_dataset_path(), expected=DEFAULT_GRID.to_dict()))
    predictor.prediction_bound(np.zeros(1), np.zeros(1), np.zeros(1))
    return predictor
