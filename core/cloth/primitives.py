"""Simple meshes for tests and benchmarks: capped cylinders, planes, a two-cylinder "legs" body."""

from __future__ import annotations

import numpy as np

from ..kinematics.twist import exp_so3


def cylinder_mesh(p0: np.ndarray, p1: np.ndarray, radius: float, rings: int = 25,
                  segments: int = 40) -> tuple[np.ndarray, np.ndarray]:
    """Closed cylinder from p0 to p1 (metres): V (rings * segments + 2, 3), F outward triangles."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    a = p1 - p0
    L = np.linalg.norm(a)
    a = a / L
    e1 = np.cross(a, [1.0, 0, 0] if abs(a[0]) < 0.9 else [0, 1.0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(a, e1)
    psi = 2 * np.pi * np.arange(segments) / segments
    circle = np.cos(psi)[:, None] * e1 + np.sin(psi)[:, None] * e2
    s = np.linspace(0.0, 1.0, rings)
    V = (p0 + s[:, None, None] * L * a + radius * circle[None]).reshape(-1, 3)
    V = np.vstack([V, p0, p1])
    i, j = np.meshgrid(np.arange(rings - 1), np.arange(segments), indexing="ij")
    q00 = i * segments + j
    q01 = i * segments + (j + 1) % segments
    q10 = (i + 1) * segments + j
    q11 = (i + 1) * segments + (j + 1) % segments
    side = np.concatenate([np.stack([q00, q01, q11], -1).reshape(-1, 3),
                           np.stack([q00, q11, q10], -1).reshape(-1, 3)])
    c0, c1 = rings * segments, rings * segments + 1
    jj = np.arange(segments)
    cap0 = np.stack([np.full(segments, c0), (jj + 1) % segments, jj], -1)
    top = (rings - 1) * segments
    cap1 = np.stack([np.full(segments, c1), top + jj, top + (jj + 1) % segments], -1)
    return V, np.concatenate([side, cap0, cap1]).astype(np.int64)


def plane_mesh(center: np.ndarray, normal: np.ndarray, size: float, n: int = 21) -> tuple[np.ndarray, np.ndarray]:
    """Square n x n vertex grid of side ``size`` metres, triangles facing ``normal``."""
    normal = np.asarray(normal, float) / np.linalg.norm(normal)
    e1 = np.cross(normal, [1.0, 0, 0] if abs(normal[0]) < 0.9 else [0, 1.0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(normal, e1)
    u = np.linspace(-size / 2, size / 2, n)
    V = (np.asarray(center, float) + u[:, None, None] * e1 + u[None, :, None] * e2).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n - 1), np.arange(n - 1), indexing="ij")
    a, b, c, d = i * n + j, (i + 1) * n + j, i * n + j + 1, (i + 1) * n + j + 1
    F = np.concatenate([np.stack([a, b, d], -1).reshape(-1, 3), np.stack([a, d, c], -1).reshape(-1, 3)])
    # e1 x e2 = normal: (b - a) ~ e1, (d - a) ~ e1 + e2 -> counter-clockwise about normal
    return V, F.astype(np.int64)


def legs_body(hip_flexion_deg: tuple[float, float] = (0.0, 0.0),
              hip_abduction_deg: tuple[float, float] = (0.0, 0.0), hip_height: float = 0.85,
              hip_half_width: float = 0.1, radius: float = 0.08, length: float = 0.8,
              rings: int = 25, segments: int = 40) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Two cylinders hanging from hip joints at (+-hip_half_width, 0, hip_height), world +Z up.

    The subject faces -Y, the left leg (index 0) is on +X.  Flexion swings a leg forward (-Y)
    about the X axis; abduction swings it outward.  Returns V (N, 3), F (M, 3), per-vertex bone
    index (N,) (0 = left leg, 1 = right leg) and the (2, 2, 3) leg axes (hip, ankle end) per leg.
    """
    Vs, Fs, bones, hips = [], [], [], []
    n = 0
    for leg, side in enumerate((1.0, -1.0)):
        hip = np.array([side * hip_half_width, 0.0, hip_height])
        down = np.array([0.0, 0.0, -length])
        flex = exp_so3(np.deg2rad(hip_flexion_deg[leg]) * np.array([-1.0, 0, 0]))  # foot to -Y
        abd = exp_so3(np.deg2rad(hip_abduction_deg[leg]) * np.array([0, -side, 0.0]))
        V, F = cylinder_mesh(hip, hip + abd @ flex @ down, radius, rings, segments)
        Vs.append(V)
        Fs.append(F + n)
        bones.append(np.full(V.shape[0], leg))
        hips.append((hip, hip + abd @ flex @ down))
        n += V.shape[0]
    return np.vstack(Vs), np.vstack(Fs), np.concatenate(bones), np.array(hips)


def capped_cylinder_sd(points: np.ndarray, p0: np.ndarray, p1: np.ndarray, radius: float) -> np.ndarray:
    """(N,) exact signed distance of (N, 3) points to the solid cylinder p0 -> p1, metres."""
    P = np.asarray(points, float).reshape(-1, 3)
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    a = p1 - p0
    L = np.linalg.norm(a)
    a = a / L
    t = (P - p0) @ a
    radial = np.linalg.norm(P - p0 - t[:, None] * a, axis=1) - radius
    axial = np.maximum(-t, t - L)
    outside = np.hypot(np.maximum(radial, 0), np.maximum(axial, 0))
    return outside + np.minimum(np.maximum(radial, axial), 0)
