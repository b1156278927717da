"""Projected model masks: project a posed mesh with a Camera and fill its triangles.

Triangles with any vertex at depth <= ``near`` (behind or crossing the camera plane) are dropped rather
than clipped, so a mesh that reaches behind the camera loses those triangles from its silhouette.
Vertices are projected with lens distortion and each triangle is filled with straight edges, which is
exact for pinhole cameras and accurate to the distortion's curvature over one triangle otherwise. Pixel
centres are on integers (OpenCV); a pixel is inside when its centre is inside (or on the edge of) one of
the triangles, tested exactly against the triangle's edges, one run of pixels per triangle row. (cv2.fillConvexPoly, used before, fills every pixel
whose centre lies in the polygon grown by half a pixel, a 0.5 px outward bias, and costs one call per
triangle.)
"""

from __future__ import annotations

import cv2
import numpy as np

from ..camera import Camera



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
    Xc = camera.world_to_camera(vertices)
    with np.errstate(divide="ignore", invalid="ignore"):
        uv = camera.camera_to_pixels(Xc, distort=True)
    return uv, Xc[:, 2]


def faces_in_front(faces: np.ndarray, depth: np.ndarray, near: float) -> np.ndarray:
    """(M,) bool triangles whose three vertices all have depth > ``near`` metres."""
    return np.all(depth[faces] > near, axis=1)


def fill_triangles(uv: np.ndarray, faces: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """(H, W) bool union of the (M, 3) triangles over (N, 2) pixel vertices; ``size`` = (w, h).

    A pixel is inside when its centre (integer coordinates) is inside or on the edge of a triangle. With
    its vertices sorted by row, each triangle's pixel rows lie between its long edge (top to bottom vertex)
    and one of its two short edges, which gives one run of pixels per row; the runs of all triangles are
    summed as +1 / -1 steps and integrated along the rows (vectorised over the triangles, grouped by their
    number of rows).
    """
    w, h = size
    out = np.zeros((h, w), bool)
    if not len(faces):
        return out
    tops = _corners_by_row(np.asarray(uv, np.float64), np.asarray(faces))  # top, middle, bottom (u, v)
    tx, ty, mx, my, bx, by = tops.T
    with np.errstate(invalid="ignore"):
        area = (bx - tx) * (my - ty) - (by - ty) * (mx - tx)
        lo = np.minimum(np.minimum(tx, mx), bx)
        hi = np.maximum(np.maximum(tx, mx), bx)
        v0 = np.maximum(np.ceil(ty), 0.0)
        v1 = np.minimum(np.floor(by), h - 1.0)
        ok = np.isfinite(area) & (area != 0) & (v1 >= v0) & (hi >= 0) & (lo <= w - 1)
    if not ok.any():
        return out
    tops, v0, v1 = tops[ok], v0[ok], v1[ok]
    rows = (v1 - v0 + 1).astype(np.intp)
    # canvas: the pixel box of the triangles; runs are +1 / -1 steps on it, integrated along its rows
    x0 = int(max(0.0, np.floor(lo[ok].min())))
    x1 = int(min(w - 1.0, np.ceil(hi[ok].max())))
    y0, y1 = int(v0.min()), int(v1.max())
    cw = x1 - x0 + 2
    starts, ends = [], []
    smaller = 0
    for size_class in _ROW_CLASSES + (int(rows.max()),):
        sel = np.flatnonzero((rows > smaller) & (rows <= size_class))
        smaller = max(smaller, size_class)
        step = max(1, _CHUNK // size_class)
        for k in range(0, len(sel), step):
            i = sel[k:k + step]
            s, e = _runs(tops[i], v0[i], v1[i], size_class, x0, x1, y0, cw)
            starts.append(s)
            ends.append(e)
    n = (y1 - y0 + 1) * cw
    steps = np.bincount(np.concatenate(starts), minlength=n) - np.bincount(np.concatenate(ends), minlength=n)
    out[y0:y1 + 1, x0:x1 + 1] = np.cumsum(steps.reshape(-1, cw), axis=1)[:, :cw - 1] > 0
    return out


def _corners_by_row(uv: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(M, 6) corners of the (M, 3) triangles over (N, 2) pixel vertices sorted by v (top, middle, bottom as
    u, v; ties keep the faces' order): three compare-swaps of the vertex indices, then one gather."""
    v = uv[:, 1]
    a, b, c = faces[:, 0], faces[:, 1], faces[:, 2]
    va, vb, vc = v.take(a), v.take(b), v.take(c)
    s = vb < va
    a, b, va, vb = np.where(s, b, a), np.where(s, a, b), np.where(s, vb, va), np.where(s, va, vb)
    s = vc < vb
    b, c, vb = np.where(s, c, b), np.where(s, b, c), np.where(s, vc, vb)
    s = vb < va
    a, b = np.where(s, b, a), np.where(s, a, b)
    return uv.take(np.stack([a, b, c], axis=1), axis=0).reshape(-1, 6)


_ROW_CLASSES = (2, 4, 8, 16, 32, 64)  # row-count classes of the vectorised fill
_CHUNK = 1 << 18  # triangle rows per numpy pass


def _edge_slope(px: np.ndarray, py: np.ndarray, qx: np.ndarray, qy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """du / dv of the edges p -> q (qy >= py) and their tolerance in u: pixel centres within it of a shared
    edge count as inside on both sides (inf / nan for horizontal edges, never used)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        slope = (qx - px) / (qy - py)
    return slope, 1e-9 * (1.0 + np.abs(slope))


def _runs(tops: np.ndarray, v0: np.ndarray, v1: np.ndarray, n_rows: int, x0: int, x1: int, y0: int, cw: int
          ) -> tuple[np.ndarray, np.ndarray]:
    """Flat canvas indices (rows of ``cw``, from pixel (x0, y0)) where the pixel runs of the (n, 6)
    triangles (top, middle, bottom vertex as u, v) in rows v0..v1 (at most ``n_rows`` each) start, and one
    past where they end."""
    tx, ty, mx, my, bx, by = (c[:, None] for c in tops.T)
    V = v0[:, None] + np.arange(n_rows, dtype=np.float64)[None, :]       # (n, rows) pixel-centre rows
    k_long, tol_long = _edge_slope(tx, ty, bx, by)
    k_top, tol_top = _edge_slope(tx, ty, mx, my)
    k_bottom, tol_bottom = _edge_slope(mx, my, bx, by)
    # no edge below the middle vertex: its row ends at the middle vertex (mx + (V - my) * 0 is exactly mx)
    flat = by <= my
    k_bottom, tol_bottom = np.where(flat, 0.0, k_bottom), np.where(flat, 0.0, tol_bottom)
    upper = V < my  # the short edge of a row: top -> middle above the middle vertex, middle -> bottom below
    with np.errstate(invalid="ignore"):
        dy = V - ty
        u_long = tx + dy * k_long
        u_short = np.where(upper, tx + dy * k_top, mx + (V - my) * k_bottom)
        tol_short = np.where(upper, tol_top, tol_bottom)
    us = np.maximum(np.ceil(np.minimum(u_long - tol_long, u_short - tol_short)), x0)
    ue = np.minimum(np.floor(np.maximum(u_long + tol_long, u_short + tol_short)), x1)
    live = np.flatnonzero((V <= v1[:, None]) & (us <= ue))
    row = (V.reshape(-1).take(live).astype(np.intp) - y0) * cw - x0
    return row + us.reshape(-1).take(live).astype(np.intp), row + ue.reshape(-1).take(live).astype(np.intp) + 1


def mask_contours(mask: np.ndarray) -> list[np.ndarray]:
    """Outer and hole boundaries of a (H, W) bool mask as (K, 2) float pixel centres of boundary pixels.

    cv2.findContours (RETR_LIST, CHAIN_APPROX_NONE): every boundary pixel, holes included, since the gap
    between an arm and the torso is silhouette outline too.
    """
    contours, _ = cv2.findContours(np.asarray(mask, np.uint8), cv2.RETR_LIST, cv2.CHAIN_APPROX_NONE)
    return [c.reshape(-1, 2).astype(np.float64) for c in contours]
