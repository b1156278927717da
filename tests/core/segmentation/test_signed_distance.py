import numpy as np
import pytest

from drapecap.core.segmentation.signed_distance import reinitialize, signed_distance


def disc(h=101, w=121, cx=60.0, cy=50.0, r=30.0):
    yy, xx = np.mgrid[:h, :w]
    return (xx - cx) ** 2 + (yy - cy) ** 2 <= r * r, np.hypot(xx - cx, yy - cy)


class TestSignedDistance:
    def test_boundary_pixels_are_half(self):
        m = np.zeros((5, 7), bool)
        m[1:4, 2:5] = True
        d = signed_distance(m)
        assert d[2, 3] == pytest.approx(1.5)     # centre pixel: 2 px to nearest outside pixel
        assert d[1, 2] == pytest.approx(0.5)     # inside boundary
        assert d[0, 2] == pytest.approx(-0.5)    # outside boundary
        assert d[2, 0] == pytest.approx(-1.5)
        assert ((d > 0) == m).all()

    def test_disc_matches_analytic(self):
        m, rad = disc()
        d = signed_distance(m)
        near = np.abs(rad - 30) < 10
        assert np.abs(d[near] - (30 - rad[near])).max() < 1.0

    def test_uniform_masks(self):
        assert (signed_distance(np.ones((4, 4), bool)) > 100).all()
        assert (signed_distance(np.zeros((4, 4), bool)) < 0).all()

    def test_rejects_3d(self):
        with pytest.raises(ValueError, match="2-D"):
            signed_distance(np.zeros((2, 2, 2)))


class TestReinitialize:
    def test_keeps_zero_level_and_subpixel_band(self):
        # a straight front at x = 10.3 with slope 2 -> reinit gives slope 1, same zero crossing
        xx = np.tile(np.arange(30, dtype=np.float32), (8, 1))
        phi = 2.0 * (10.3 - xx)
        r = reinitialize(phi)
        assert ((r > 0) == (phi > 0)).all()
        np.testing.assert_allclose(r[:, 10], 0.3, atol=1e-5)
        np.testing.assert_allclose(r[:, 11], -0.7, atol=1e-5)
        np.testing.assert_allclose(r[:, 20], -9.5, atol=1e-5)   # binary SDF beyond the band

    def test_distance_function(self):
        m, rad = disc()
        r = reinitialize(5.0 * signed_distance(m))
        near = np.abs(rad - 30) < 6
        assert np.abs(r[near] - (30 - rad[near])).max() < 1.0
