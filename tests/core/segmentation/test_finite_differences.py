import numpy as np
import pytest

from drapecap.core.segmentation.finite_differences import (curvature, curvature_at, curvature_from_values,
                                                           gradient_at, gradient_from_values, interior_indices,
                                                           pad_edge, refresh_padding, stencil)


class TestPadEdge:
    def test_replicates(self):
        P = pad_edge(np.array([[1.0, 2.0], [3.0, 4.0]]))
        assert P.shape == (4, 4) and P.dtype == np.float32
        np.testing.assert_array_equal(P[0], [1, 1, 2, 2])
        np.testing.assert_array_equal(P[:, -1], [2, 2, 4, 4])


class TestRefreshPadding:
    def test_in_place(self):
        P = pad_edge(np.zeros((3, 3)))
        P[1, 1] = 5.0
        refresh_padding(P)
        assert P[0, 1] == 5.0 and P[1, 0] == 5.0 and P[0, 0] == 5.0


class TestInteriorIndices:
    def test_maps_pixel(self):
        P = pad_edge(np.arange(12.0).reshape(3, 4))
        idx = interior_indices((3, 4), np.array([2]), np.array([1]))
        assert P.ravel()[idx][0] == 9.0


class TestStencil:
    def test_neighbour_order(self):
        P = pad_edge(np.arange(20.0).reshape(4, 5))          # padded stride 7
        idx = interior_indices((4, 5), np.array([1]), np.array([2]))
        vals = P.ravel()[stencil(idx, 7)][:, 0]
        # centre 7, +x 8, -x 6, +y 12, -y 2, +y+x 13, +y-x 11, -y+x 3, -y-x 1
        np.testing.assert_array_equal(vals, [7, 8, 6, 12, 2, 13, 11, 3, 1])


class TestGradientFromValues:
    def test_central_differences(self):
        v = np.array([[0.0], [3.0], [1.0], [10.0], [4.0], [0], [0], [0], [0]])
        gx, gy = gradient_from_values(v)
        assert gx[0] == 1.0 and gy[0] == 3.0


class TestCurvatureFromValues:
    def test_clipped(self):
        v = np.zeros((9, 1))
        v[1] = v[2] = 1.0      # pxx = 2 with a tiny gradient: clipped to +1
        v[3] = 1e-3
        assert curvature_from_values(v)[0] == 1.0


class TestGradientAt:
    def test_linear_ramp(self):
        yy, xx = np.mgrid[:6, :7].astype(np.float32)
        P = pad_edge(2 * xx - 3 * yy)
        idx = interior_indices((6, 7), np.array([3]), np.array([3]))
        gx, gy = gradient_at(P, idx)
        assert gx[0] == pytest.approx(2.0) and gy[0] == pytest.approx(-3.0)


class TestCurvatureAt:
    def test_matches_whole_grid(self):
        phi = np.random.default_rng(0).normal(size=(9, 11)).astype(np.float32)
        k = curvature(phi)
        idx = interior_indices(phi.shape, np.array([4, 0]), np.array([5, 10]))
        np.testing.assert_allclose(curvature_at(pad_edge(phi), idx), [k[4, 5], k[0, 10]])


class TestCurvature:
    def test_disc_is_minus_one_over_r(self):
        yy, xx = np.mgrid[:121, :121]
        rad = np.hypot(xx - 60.0, yy - 60.0)
        k = curvature((20.0 - rad).astype(np.float32))
        ring = np.abs(rad - 20) < 0.7
        np.testing.assert_allclose(k[ring], -1 / rad[ring], rtol=0.02)

    def test_straight_front_is_zero(self):
        xx = np.tile(np.arange(20, dtype=np.float32), (5, 1))
        assert np.abs(curvature(5.0 - xx)[:, 2:-2]).max() < 1e-6
