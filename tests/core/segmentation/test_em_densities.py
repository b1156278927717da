import numpy as np
import pytest

from drapecap.core.segmentation.em_densities import RegionDensities
from drapecap.core.segmentation.params import LevelSetParams


def two_colour_image(rng):
    img = np.empty((40, 40, 3), np.uint8)
    img[:] = (40, 90, 200)
    img[:, 20:] = (200, 90, 40)
    return np.clip(img + rng.normal(0, 3, img.shape), 0, 255).astype(np.uint8)


class TestRegionDensities:
    def test_log_ratio_sign_follows_regions(self):
        rng = np.random.default_rng(0)
        img = two_colour_image(rng)
        d = RegionDensities(img, None, LevelSetParams())
        w1 = np.zeros((40, 40))
        w1[:, :20] = 1.0
        d.update(w1.ravel())
        lr = d.log_ratio(np.arange(40 * 40)).reshape(40, 40)
        assert (lr[:, :20] > 3).all() and (lr[:, 20:] < -3).all()
        assert np.abs(lr).max() <= LevelSetParams().max_log_ratio
        assert lr.dtype == np.float32

    def test_plate_explains_background(self):
        rng = np.random.default_rng(1)
        img = two_colour_image(rng)
        plate = img.copy()
        plate[:, :20] = (200, 90, 40)           # background plate; the left half is the object
        params = LevelSetParams(plate_sigma_min=2.0)
        d = RegionDensities(img, plate, params)
        w1 = np.zeros((40, 40))
        w1[:, :20] = 1.0
        d.update(w1.ravel())
        assert d.sigma == pytest.approx(params.plate_sigma_min)   # image == plate on background
        assert d.share > 0.9
        lr = d.log_ratio(np.arange(40 * 40)).reshape(40, 40)
        assert (lr[:, 20:] < -3).all() and (lr[:, :20] > 3).all()
