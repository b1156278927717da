import numpy as np

from drapecap.core.correspondence.robust_weights import huber_weights


class TestHuberWeights:
    def test_values(self):
        np.testing.assert_allclose(huber_weights(np.array([0.0, 1.0, 4.0]), 2.0), [1.0, 1.0, 0.5])
