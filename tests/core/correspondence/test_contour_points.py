import numpy as np
import pytest

from drapecap.core.correspondence.contour_points import level_set_contour, level_set_contour_normals, mask_contour
from drapecap.core.segmentation.signed_distance import signed_distance


class TestLevelSetContour:
    def test_linear_interpolation(self):
        xx = np.tile(np.arange(8, dtype=float), (3, 1))
        pts = level_set_contour(3.3 - xx)
        np.testing.assert_allclose(pts, [[3.3, 0], [3.3, 1], [3.3, 2]])

    def test_vertical_crossing(self):
        yy = np.tile(np.arange(6, dtype=float)[:, None], (1, 2))
        np.testing.assert_allclose(level_set_contour(yy - 2.25), [[0, 2.25], [1, 2.25]])

    def test_rejects_1d(self):
        with pytest.raises(ValueError, match="2-D"):
            level_set_contour(np.zeros(4))


class TestMaskContour:
    def test_square_outline_on_pixel_edges(self):
        m = np.zeros((30, 30), bool)
        m[10:20, 5:15] = True
        pts = mask_contour(m)
        assert len(pts) == 40
        xs = pts[np.isclose(pts[:, 0] % 1, 0.5), 0]
        ys = pts[np.isclose(pts[:, 1] % 1, 0.5), 1]
        assert set(xs) == {4.5, 14.5} and set(ys) == {9.5, 19.5}


class TestLevelSetContourNormals:
    def test_disc_normals_are_radial_outward(self):
        yy, xx = np.mgrid[:80, :90]
        phi = 25.0 - np.hypot(xx - 45.3, yy - 40.1)
        pts = level_set_contour(phi)
        n = level_set_contour_normals(phi)
        radial = (pts - [45.3, 40.1]) / np.linalg.norm(pts - [45.3, 40.1], axis=1)[:, None]
        assert n.shape == pts.shape
        assert np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", n, radial), -1, 1))).max() < 2.0

    def test_mask_square_sides(self):
        m = np.zeros((30, 30), bool)
        m[10:20, 5:15] = True
        phi = signed_distance(m)
        pts, n = level_set_contour(phi), level_set_contour_normals(phi)
        left = np.isclose(pts[:, 0], 4.5) & (pts[:, 1] > 11) & (pts[:, 1] < 18)
        np.testing.assert_allclose(n[left], np.tile([-1.0, 0.0], (left.sum(), 1)), atol=1e-12)
