import numpy as np
import pytest

from drapecap.core.silhouette.rasterize import (faces_in_front, fill_triangles, mask_contours, project_vertices,
                                                validate_vertices)


class TestValidateVertices:
    def test_rejects(self):
        with pytest.raises(ValueError, match="body.*\\(N, 3\\)"):
            validate_vertices(np.zeros((4, 2)), "body")
        with pytest.raises(ValueError, match="body.*non-finite"):
            validate_vertices(np.array([[0, 0, np.nan]]), "body")


class TestProjectVertices:
    def test_depth_and_pixels(self, make_axis_camera):
        cam = make_axis_camera(4.0)
        uv, depth = project_vertices(np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 1.0]]), cam)
        np.testing.assert_allclose(depth, [4.0, 5.0])
        np.testing.assert_allclose(uv, [[319.5, 239.5], [319.5 + 800 * 0.1, 239.5]])


class TestFacesInFront:
    def test_drops_crossing(self):
        f = np.array([[0, 1, 2], [1, 2, 3]])
        assert list(faces_in_front(f, np.array([1.0, 2.0, 3.0, -1.0]), 0.01)) == [True, False]


class TestFillTriangles:
    def test_pixel_centre_rule_square(self):
        uv = np.array([[1.5, 1.5], [5.5, 1.5], [5.5, 4.5], [1.5, 4.5]])
        m = fill_triangles(uv, np.array([[0, 1, 2], [0, 2, 3]]), (8, 6))
        ys, xs = np.nonzero(m)
        assert (xs.min(), xs.max(), ys.min(), ys.max()) == (2, 5, 2, 4)

    def test_overlaps_are_union(self):
        uv = np.array([[10, 10], [60, 10], [10, 60], [20, 20], [70, 20], [20, 70]], float)
        both = fill_triangles(uv, np.array([[0, 1, 2], [3, 4, 5]]), (100, 100))
        a = fill_triangles(uv, np.array([[0, 1, 2]]), (100, 100))
        b = fill_triangles(uv, np.array([[3, 4, 5]]), (100, 100))
        assert (both == (a | b)).all() and both[25, 25]

    def test_matches_brute_force_pixel_centre_test(self):
        """Random triangles (integer and half-pixel vertices put pixel centres exactly on edges and vertices,
        flat tops and bottoms, shared edges) against a per-pixel test of the three edge functions."""
        rng = np.random.default_rng(7)
        vs, us = np.mgrid[0:30, 0:40].astype(float)
        for trial in range(300):
            n = int(rng.integers(1, 12))
            uv = rng.integers(-5, 45, (3 * n, 2)).astype(float) if trial % 2 else \
                np.round(rng.uniform(-10, 50, (3 * n, 2)) * 2) / 2
            faces = rng.permutation(3 * n).reshape(n, 3)
            expect = np.zeros((30, 40), bool)
            for a, b, c in uv[faces]:
                area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
                if area == 0:
                    continue
                if area < 0:
                    b, c = c, b
                inside = np.ones_like(expect)
                for p, q in ((a, b), (b, c), (c, a)):  # exact: integer and half-integer coordinates
                    inside &= (q[0] - p[0]) * (vs - p[1]) - (q[1] - p[1]) * (us - p[0]) >= 0
                expect |= inside
            assert (fill_triangles(uv, faces, (40, 30)) == expect).all(), trial

    def test_corner_order_does_not_matter(self):
        """Every ordering of each triangle's corners (ties in v among them) gives the same mask."""
        rng = np.random.default_rng(3)
        uv = np.round(rng.uniform(-5, 45, (60, 2)) * 2) / 2
        uv[1::3, 1] = uv[0::3, 1]  # flat tops or bottoms
        faces = np.arange(60).reshape(20, 3)
        masks = {fill_triangles(uv, faces[:, list(p)], (40, 30)).tobytes()
                 for p in ((0, 1, 2), (0, 2, 1), (1, 0, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0))}
        assert len(masks) == 1

    def test_offscreen_and_empty(self):
        uv = np.array([[-50, -50], [-40, -50], [-50, -40]], float)
        assert not fill_triangles(uv, np.array([[0, 1, 2]]), (10, 10)).any()
        assert not fill_triangles(uv, np.zeros((0, 3), int), (10, 10)).any()


class TestMaskContours:
    def test_outer_and_hole(self):
        m = np.zeros((20, 20), bool)
        m[2:18, 2:18] = True
        m[8:12, 8:12] = False
        cs = mask_contours(m)
        assert len(cs) == 2
        pts = np.concatenate(cs)
        assert pts.min() == 2 and pts.max() == 17
        hole = min(cs, key=len)                                    # traced on the inside pixels around it
        assert hole.min() == 7 and hole.max() == 12
