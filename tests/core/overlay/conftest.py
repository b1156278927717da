"""Cameras and a triangle whose projection is known exactly (pixel centres on integers)."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.camera import Camera

SIZE = (100, 80)
F_PX = 100.0
DEPTH = 2.0
# Pixel corners of a right triangle: legs along u and v, hypotenuse u + v = 70.5, so every pixel
# centre is at least 0.3 px (legs) or 0.35 px (hypotenuse) from its outline.
TRIANGLE_UV = np.array([[20.3, 10.3], [60.2, 10.3], [20.3, 50.2]])


def pinhole(dist=(), size=SIZE, name: str = "cam_a", fisheye: bool = False) -> Camera:
    """Camera at the origin looking down +z (world = camera axes), f = 100 px, centre (50, 40)."""
    K = np.array([[F_PX, 0, 50.0], [0, F_PX, 40.0], [0, 0, 1]])
    return Camera(name, K, np.asarray(dist, float), np.eye(3), np.zeros(3), size, fisheye=fisheye)


def lift(uv: np.ndarray, depth: float = DEPTH) -> np.ndarray:
    """(N, 2) ideal pixels of ``pinhole()`` -> (N, 3) world points at ``depth`` metres."""
    xn = (np.asarray(uv, float) - [50.0, 40.0]) / F_PX
    return np.column_stack([xn * depth, np.full(len(xn), depth)])


def inside_triangle(points: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """(N,) bool points strictly inside the 2D triangle (3, 2) (either winding)."""
    a, b, c = tri
    def side(p, q, r):
        return (q[0] - p[0]) * (r[:, 1] - p[1]) - (q[1] - p[1]) * (r[:, 0] - p[0])
    s1, s2, s3 = side(a, b, points), side(b, c, points), side(c, a, points)
    return ((s1 > 0) & (s2 > 0) & (s3 > 0)) | ((s1 < 0) & (s2 < 0) & (s3 < 0))


@pytest.fixture
def camera() -> Camera:
    return pinhole()
