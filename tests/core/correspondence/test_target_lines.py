"""Point-line correspondences built from camera pixels."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.camera import Camera, look_at
from drapecap.core.correspondence.target_lines import CorrespondenceError, LineCorrespondences
from drapecap.core.pose.solver import line_residuals


def cameras() -> list[Camera]:
    out = []
    for k, eye in enumerate(([3.0, 0, 1], [0, -3.0, 1.5])):
        R, t = look_at(eye, [0, 0, 0.8])
        out.append(Camera(f"cam{k}", [[900 + 100 * k, 0, 320], [0, 910 + 100 * k, 240], [0, 0, 1]],
                          [-0.1, 0.02, 0.001, -0.001], R, t, (640, 480)))
    return out


class TestFromPixels:
    def test_lines_pass_through_the_projected_points(self):
        cams = cameras()
        X = np.random.default_rng(0).uniform([-0.3, -0.3, 0.3], [0.3, 0.3, 1.3], size=(30, 3))
        ci = np.repeat([0, 1], 30)
        uv = np.concatenate([c.project(X) for c in cams])  # distorted pixels
        corr = LineCorrespondences.from_pixels(cams, ci, np.tile(np.arange(30), 2), uv)
        r = line_residuals(np.tile(X, (2, 1)), corr)
        assert np.max(np.linalg.norm(r, axis=1)) < 1e-9
        np.testing.assert_allclose(corr.origins[:30], np.broadcast_to(cams[0].center, (30, 3)))
        np.testing.assert_array_equal(corr.focal, np.repeat([905.0, 1005.0], 30))
        np.testing.assert_array_equal(corr.weights, np.ones(60))

    def test_bad_camera_index(self):
        with pytest.raises(CorrespondenceError, match="camera index outside 0..1"):
            LineCorrespondences.from_pixels(cameras(), [2], [0], [[1.0, 2.0]])
        with pytest.raises(CorrespondenceError, match="2 camera indices but 1 pixels"):
            LineCorrespondences.from_pixels(cameras(), [0, 1], [0, 1], [[1.0, 2.0]])


class TestLineCorrespondences:
    def test_validation_names_the_field(self):
        n, m = [[0, 0, 1.0]], [[0, -1.0, 0]]
        with pytest.raises(CorrespondenceError, match="silhouette: n must be unit"):
            LineCorrespondences([0], [[0, 0, 2.0]], m, source="silhouette")
        with pytest.raises(CorrespondenceError, match="silhouette: m must be orthogonal"):
            LineCorrespondences([0], n, [[0, 0, 1.0]], source="silhouette")
        with pytest.raises(CorrespondenceError, match=r"silhouette: weights must be \(1,\)"):
            LineCorrespondences([0], n, m, [-1.0], source="silhouette")
        with pytest.raises(CorrespondenceError, match=r"silhouette: m must be finite \(1, 3\)"):
            LineCorrespondences([0], n, [[0, 1.0]], source="silhouette")
        with pytest.raises(CorrespondenceError, match="silhouette: indices must be integers"):
            LineCorrespondences([0.5], n, m, source="silhouette")

    def test_concatenate(self):
        a = LineCorrespondences([0], [[0, 0, 1.0]], [[0, -1.0, 0]], [0.5], [[1.0, 0, 0]], [100.0])
        b = LineCorrespondences([3], [[1.0, 0, 0]], [[0, 0, 1.0]], None, [[0, 1.0, 0]], [200.0])
        c = LineCorrespondences.concatenate([a, b])
        np.testing.assert_array_equal(c.indices, [0, 3])
        np.testing.assert_array_equal(c.weights, [0.5, 1.0])
        np.testing.assert_array_equal(c.focal, [100.0, 200.0])
        d = LineCorrespondences.concatenate([a, LineCorrespondences([1], [[1.0, 0, 0]], [[0, 0, 1.0]])])
        assert d.origins is None and d.focal is None and len(d) == 2
