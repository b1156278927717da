import numpy as np
import pytest

from drapecap.core.camera import Camera, look_at
from drapecap.core.correspondence.rim_matching import Correspondences
from drapecap.core.correspondence.target_lines import target_lines


def cameras():
    K = np.array([[700.0, 0, 320], [0, 700.0, 240], [0, 0, 1]])
    out = []
    for eye in ([3.0, 0.0, 1.0], [0.0, -3.0, 1.2]):
        R, t = look_at(np.array(eye), np.zeros(3))
        out.append(Camera(f"c{len(out)}", K, np.array([0.05, -0.01, 0, 0, 0]), R, t, (640, 480)))
    return out


class TestTargetLines:
    def test_lines_contain_the_projected_points(self):
        cams = cameras()
        X = np.array([[0.1, 0.2, 0.3], [-0.2, 0.1, 0.5], [0.0, 0.0, 0.9]])
        cam_idx = np.array([0, 1, 1])
        uv = np.stack([cams[c].project(x[None])[0] for c, x in zip(cam_idx, X)])
        k = len(X)
        corr = Correspondences(np.arange(k), uv, uv, np.zeros(k), np.ones(k), cam_idx, np.zeros(k, np.int8))
        n, m = target_lines(corr, cams)
        np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0)
        np.testing.assert_allclose(np.cross(X, n) - m, 0.0, atol=1e-9)

    def test_bad_camera_index(self):
        corr = Correspondences(np.arange(1), np.zeros((1, 2)), np.zeros((1, 2)), np.zeros(1), np.ones(1),
                               np.array([5]), np.zeros(1, np.int8))
        with pytest.raises(ValueError, match="camera index 5 but 2 cameras"):
            target_lines(corr, cameras())
