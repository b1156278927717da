"""Test meshes (outward counter-clockwise triangles) and a 640x480 pinhole camera on the world z axis."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.camera import Camera

F_PX = 800.0
SIZE = (640, 480)


def icosphere(subdivisions: int, radius: float = 1.0, center=(0.0, 0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    t = (1 + 5 ** 0.5) / 2
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
         (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
         (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11),
         (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    verts = [np.array(p, float) / np.linalg.norm(p) for p in v]
    faces = f
    for _ in range(subdivisions):
        cache: dict = {}

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in cache:
                m = verts[a] + verts[b]
                verts.append(m / np.linalg.norm(m))
                cache[key] = len(verts) - 1
            return cache[key]

        new = []
        for a, b, c in faces:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            new += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = new
    return np.array(verts) * radius + np.asarray(center, float), np.array(faces, np.int64)


def cube(side: float = 1.0, center=(0.0, 0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    v = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)]) * side
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    f = []
    for a, b, c, d in quads:
        f += [(a, b, c), (a, c, d)]
    return v + np.asarray(center, float), np.array(f, np.int64)


def axis_camera(distance: float, dist=()) -> Camera:
    """Camera at (0, 0, −distance) looking along +z, principal point at the image centre."""
    K = np.array([[F_PX, 0, (SIZE[0] - 1) / 2], [0, F_PX, (SIZE[1] - 1) / 2], [0, 0, 1]])
    return Camera("axis", K, np.asarray(dist, float), np.eye(3), np.array([0.0, 0.0, distance]), SIZE)


@pytest.fixture(scope="module")
def sphere_mesh():
    return icosphere(4, 0.5)


@pytest.fixture(scope="session")
def make_icosphere():
    return icosphere


@pytest.fixture(scope="session")
def make_cube():
    return cube


@pytest.fixture(scope="session")
def make_axis_camera():
    return axis_camera
