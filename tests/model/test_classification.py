"""The classification rule (the paper's Fig. 4), for one belief and for arrays of them."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from pacexec._model.classification import classify, classify_arrays
from pacexec._model.world import Belief, World

#: W = 0.5 and k = 2, so that the boundaries below are exact in binary floating point.
WORLD = World(robot_width=0.5)


class TestClassifyArrays:
    """Masks of passable and impassable beliefs; neither is unknown."""

    def test_the_bands_are_strict_and_an_exact_width_is_never_unknown(self) -> None:
        mu = np.array([1.0, 0.25, 0.5, 0.75, 0.625, 0.5, 0.375])
        sigma = np.array([0.0625, 0.0625, 0.0625, 0.125, 0.0, 0.0, 0.0])

        passable, impassable = classify_arrays(WORLD, mu, sigma)

        # 0.75 - 2 * 0.125 == W lies on the boundary: unknown. At sigma 0, mu == W is impassable.
        assert passable.tolist() == [True, False, False, False, True, False, False]
        assert impassable.tolist() == [False, True, False, False, False, True, True]

    def test_it_broadcasts_one_sigma_over_many_means(self) -> None:
        passable, impassable = classify_arrays(WORLD, np.array([[0.1, 1.5]]), 0.1)

        assert passable.shape == impassable.shape == (1, 2)
        assert passable.tolist() == [[False, True]]

    @given(
        mu=st.floats(-1.0, 3.0),
        sigma=st.one_of(st.just(0.0), st.floats(0.0, 1.0)),
    )
    def test_it_agrees_with_the_classification_of_one_belief(self, mu: float, sigma: float) -> None:
        passable, impassable = classify_arrays(WORLD, [mu], [sigma])
        expected = "passable" if passable[0] else "impassable" if impassable[0] else "unknown"

        assert not (passable[0] and impassable[0])
        assert classify(WORLD, Belief(mu, sigma)) == expected
