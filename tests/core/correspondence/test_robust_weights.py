import numpy as np
import pytest

from drapecap.core.correspondence.robust_weights import (huber_weights, robust_scale, robust_weights,
                                                          tukey_weights)


class TestRobustScale:
    def test_mad_and_floor(self):
        assert robust_scale(np.array([1.0, -2.0, 3.0, 100.0, 2.0]), 0.1) == pytest.approx(1.4826 * 2.0)
        assert robust_scale(np.zeros(5), 0.7) == 0.7
        assert robust_scale(np.zeros(0), 0.7) == 0.7


class TestTukeyWeights:
    def test_values(self):
        np.testing.assert_allclose(tukey_weights(np.array([0.0, 5.0, -5.0, 10.0, 20.0]), 10.0),
                                   [1.0, 0.5625, 0.5625, 0.0, 0.0])


class TestHuberWeights:
    def test_values(self):
        np.testing.assert_allclose(huber_weights(np.array([0.0, 1.0, 4.0]), 2.0), [1.0, 1.0, 0.5])


class TestRobustWeights:
    def test_huber_with_cutoff(self):
        w = robust_weights(np.array([0.5, 4.0, 30.0]), "huber", 1.0, 20.0)
        np.testing.assert_allclose(w, [1.0, 1.345 / 4.0, 0.0])

    def test_unknown(self):
        with pytest.raises(ValueError, match="cauchy"):
            robust_weights(np.zeros(1), "cauchy", 1.0, 1.0)
