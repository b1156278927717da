"""Projected model masks: project a posed mesh with a Camera and fill its triangles.

Triangles with any vertex at depth <= ``near`` (behind or crossing the camera plane) are dropped rather
than clipped, so a mesh that reaches behind the camera loses those triangles from its silhouette.
Vertices are projected with lens distortion and each triangle is filled with straight edges
(cv2.fillConvexPoly, 4 fractional bits), which is exact for pinhole cameras and accurate to the
distortion's curvature over one triangle otherwise. Pixel centres are on integers (OpenCV); a pixel is
inside when its centre is inside the union of the triangles. cv2 fills every pixel whose centre lies in
the polygon grown by half a pixel along x and y (a 0.5 px outward bias, +1 % area at r = 100 px), so
triangles are filled on a 2x grid and a pixel is kept when all four of its sub-pixels are filled,
which reproduces the centre rule exactly for axis-aligned edges and to ~0.1 px otherwise.
"""

from __future__ import annotations

import cv2
import numpy as np

from ..camera import Camera

_SHIFT = 4
_LIMIT = 1 << 20  # |pixel coordinate| clamp keeping shifted int32 coordinates valid


def validate_vertices(vertices: np.ndarray, what: str = "mesh") -> np.ndarray:
    """(N, 3) float64 copy of ``vertices``; raises naming ``what`` when the shape or values are wrong."""
    v = np.asarray(vertices, dtype=np.float64)
    if v.ndim != 2 or v.shape[1] != 3:
        raise ValueError(f"{what}: vertices must be (N, 3) metres, got shape {v.shape}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{what}: vertices contain non-finite values")
    return v


def project_vertices(vertices: np.ndarray, camera: Camera) -> tuple[np.ndarray, np.ndarray]:
    """(N, 3) world metres -> ((N, 2) distorted pixels, (N,) depth along the optical axis in metres).

    Pixels of vertices at depth 0 are inf / nan (no warning); callers drop those faces by depth.
    """
    depth = camera.world_to_camera(vertices)[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        uv = camera.project(vertices, distort=True)
    return uv, depth


def faces_in_front(faces: np.ndarray, depth: np.ndarray, near: float) -> np.ndarray:
    """(M,) bool triangles whose three vertices all have depth > ``near`` metres."""
    return np.all(depth[faces] > near, axis=1)


def fill_triangles(uv: np.ndarray, faces: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """(H, W) bool union of the (M, 3) triangles over (N, 2) pixel vertices; ``size`` = (w, h)."""
    w, h = size
    out = np.zeros((h, w), bool)
    if not len(faces):
        return out
    tri = uv[faces]                                           # (M, 3, 2)
    lo, hi = tri.min(axis=1), tri.max(axis=1)
    on = (hi[:, 0] >= -0.5) & (lo[:, 0] <= w - 0.5) & (hi[:, 1] >= -0.5) & (lo[:, 1] <= h - 0.5)
    if not on.any():
        return out
    # canvas = pixel box of the on-screen triangles; full-res pixel centre x -> 2x grid centre 2x + 0.5
    x0 = max(0, int(np.floor(lo[on, 0].min())))
    y0 = max(0, int(np.floor(lo[on, 1].min())))
    x1 = min(w, int(np.ceil(hi[on, 0].max())) + 1)
    y1 = min(h, int(np.ceil(hi[on, 1].max())) + 1)
    img = np.zeros((2 * (y1 - y0), 2 * (x1 - x0)), np.uint8)
    sub = 2.0 * (np.clip(tri[on], -_LIMIT, _LIMIT) - (x0, y0)) + 0.5
    for p in np.round(sub * (1 << _SHIFT)).astype(np.int32):
        cv2.fillConvexPoly(img, p, 1, cv2.LINE_8, _SHIFT)
    out[y0:y1, x0:x1] = (img[0::2, 0::2] & img[0::2, 1::2] & img[1::2, 0::2] & img[1::2, 1::2]).astype(bool)
    return out


def mask_contours(mask: np.ndarray) -> list[np.ndarray]:
    """Outer and hole boundaries of a (H, W) bool mask as (K, 2) float pixel centres of boundary pixels.

    cv2.findContours (RETR_LIST, CHAIN_APPROX_NONE): every boundary pixel, holes included, since the gap
    between an arm and the torso is silhouette outline too.
    """
    contours, _ = cv2.findContours(np.asarray(mask, np.uint8), cv2.RETR_LIST, cv2.CHAIN_APPROX_NONE)
    return [c.reshape(-1, 2).astype(np.float64) for c in contours]
