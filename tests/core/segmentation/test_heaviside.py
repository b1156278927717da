import numpy as np
import pytest
from scipy.integrate import quad

from drapecap.core.segmentation.heaviside import heaviside, heaviside_derivative


class TestHeaviside:
    @pytest.mark.parametrize("kind", ["erf", "atan"])
    def test_half_at_zero_and_limits(self, kind):
        assert heaviside(0.0, 1.5, kind) == pytest.approx(0.5, abs=1e-15)
        assert heaviside(1e6, 1.5, kind) == pytest.approx(1.0, abs=1e-5)
        assert heaviside(-1e6, 1.5, kind) == pytest.approx(0.0, abs=1e-5)

    def test_erf_is_gaussian_cdf(self):
        # H(ε) = Φ_normal(1) = 0.841344746...
        assert heaviside(2.0, 2.0, "erf") == pytest.approx(0.8413447460685429, abs=1e-12)

    def test_atan_value(self):
        assert heaviside(1.0, 1.0, "atan") == pytest.approx(0.75, abs=1e-12)

    def test_bad_arguments(self):
        with pytest.raises(ValueError, match="kind"):
            heaviside(0.0, 1.0, "tanh")
        with pytest.raises(ValueError, match="epsilon"):
            heaviside(0.0, 0.0)


class TestHeavisideDerivative:
    @pytest.mark.parametrize("kind", ["erf", "atan"])
    def test_is_derivative(self, kind):
        s = np.linspace(-5, 5, 41)
        h = 1e-5
        num = (heaviside(s + h, 1.3, kind) - heaviside(s - h, 1.3, kind)) / (2 * h)
        np.testing.assert_allclose(heaviside_derivative(s, 1.3, kind), num, rtol=1e-6, atol=1e-10)

    @pytest.mark.parametrize("kind", ["erf", "atan"])
    def test_integrates_to_one(self, kind):
        val, _ = quad(lambda s: float(heaviside_derivative(s, 0.7, kind)), -np.inf, np.inf)
        assert val == pytest.approx(1.0, abs=1e-8)

    def test_erf_peak(self):
        assert heaviside_derivative(0.0, 1.0, "erf") == pytest.approx(1 / np.sqrt(2 * np.pi), abs=1e-15)
