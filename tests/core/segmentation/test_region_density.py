import numpy as np
import pytest

from drapecap.core.segmentation.region_density import (colour_bin_indices, histogram_density, plate_density,
                                                       plate_residual, robust_plate_sigma, smooth_histogram,
                                                       to_colour_space)


class TestToColourSpace:
    def test_rgb_identity_and_ycrcb(self):
        img = np.full((1, 1, 3), 200, np.uint8)
        assert to_colour_space(img, "rgb") is img
        assert tuple(to_colour_space(img, "ycrcb")[0, 0]) == (200, 128, 128)   # grey: neutral chroma

    def test_unknown(self):
        with pytest.raises(ValueError, match="colour space"):
            to_colour_space(np.zeros((1, 1, 3), np.uint8), "hsv")


class TestColourBinIndices:
    def test_index_layout(self):
        img = np.array([[[0, 0, 0], [255, 255, 255], [8, 16, 24]]], np.uint8)
        np.testing.assert_array_equal(colour_bin_indices(img, 32)[0], [0, 32 ** 3 - 1, (1 * 32 + 2) * 32 + 3])

    def test_bad_bins(self):
        with pytest.raises(ValueError, match="divide 256"):
            colour_bin_indices(np.zeros((1, 1, 3), np.uint8), 30)


class TestSmoothHistogram:
    def test_matches_scipy(self):
        from scipy.ndimage import gaussian_filter
        h = np.random.default_rng(0).random((8, 8, 8))
        np.testing.assert_allclose(smooth_histogram(h, 1.0), gaussian_filter(h, 1.0, mode="constant", truncate=2.5),
                                   atol=1e-12)


class TestHistogramDensity:
    def test_integrates_to_one(self):
        idx = np.array([0, 5, 5, 7])
        d = histogram_density(idx, np.ones(4), 8, 1.0, 0.01)
        assert d.sum() * (256 / 8) ** 3 == pytest.approx(1.0)
        assert d[5] > d[7] > d[100] > 0

    def test_floor_only_for_empty(self):
        d = histogram_density(np.array([1]), np.zeros(1), 4, 0.0, 0.0)
        np.testing.assert_allclose(d, 1 / 256 ** 3)


class TestRobustPlateSigma:
    def test_mad_ignores_outliers(self):
        rng = np.random.default_rng(0)
        plate = np.full((200, 200, 3), 100, np.uint8)
        img = np.clip(100 + rng.normal(0, 5, plate.shape), 0, 255).astype(np.uint8)
        img[:40] = 250                              # 20 % gross outliers
        diff = plate_residual(img, plate)
        s = robust_plate_sigma(diff, np.ones((200, 200), bool), 1.0)
        assert 4.5 < s < 7.0
        assert robust_plate_sigma(diff, np.zeros((200, 200), bool), 2.0) == 2.0


class TestPlateDifference:
    def test_signed(self):
        d = plate_residual(np.array([[[0, 10, 255]]], np.uint8), np.array([[[5, 5, 0]]], np.uint8))
        np.testing.assert_array_equal(d[0, 0], [-5, 5, 255])
        assert d.dtype == np.float32


class TestPlateDensity:
    def test_gaussian_value(self):
        d = plate_density(np.array([0.0, 25.0]), 5.0)
        peak = (2 * np.pi * 25) ** -1.5
        np.testing.assert_allclose(d, [peak, peak * np.exp(-0.5)], rtol=1e-12)
