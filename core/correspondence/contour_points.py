"""Sub-pixel contour points of a segmentation: the zero level of Φ between 4-adjacent pixels.

Wherever Φ changes sign between two horizontally or vertically adjacent pixel centres, the crossing is
interpolated linearly. For a binary mask (Φ = ±0.5, see ``signed_distance``) the points are the
midpoints of the pixel edges between inside and outside, i.e. the outline of the pixelised region.
Points are spaced at most one pixel apart along the contour. Outward normals are −∇Φ/|∇Φ| from central
differences averaged over the two pixels of each crossing.
"""

from __future__ import annotations

import numpy as np

from ..segmentation.signed_distance import signed_distance


def _check(phi: np.ndarray) -> np.ndarray:
    phi = np.asarray(phi, np.float64)
    if phi.ndim != 2:
        raise ValueError(f"level_set_contour: phi must be 2-D (H, W), got shape {phi.shape}")
    return phi


def _crossings(phi: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, int]]:
    """Per axis (1 = between columns, 0 = between rows): rows, cols of the first pixel, fraction t."""
    inside = phi > 0
    out = []
    for axis in (1, 0):
        if axis == 1:
            r, c = np.nonzero(inside[:, :-1] != inside[:, 1:])
            fa, fb = phi[r, c], phi[r, c + 1]
        else:
            r, c = np.nonzero(inside[:-1, :] != inside[1:, :])
            fa, fb = phi[r, c], phi[r + 1, c]
        out.append((r, c, fa / (fa - fb), axis))
    return out


def level_set_contour(phi: np.ndarray) -> np.ndarray:
    """(P, 2) float (u, v) pixel positions of the zero crossings of a (H, W) level-set function (> 0 inside)."""
    phi = _check(phi)
    pts = [np.stack([c + t, r.astype(float)], 1) if axis == 1 else np.stack([c.astype(float), r + t], 1)
           for r, c, t, axis in _crossings(phi)]
    return np.concatenate(pts)


def level_set_contour_normals(phi: np.ndarray) -> np.ndarray:
    """(P, 2) unit outward normals at the points of ``level_set_contour(phi)``, same order."""
    phi = _check(phi)
    P = np.pad(phi, 1, mode="edge")
    out = []
    for r, c, _, axis in _crossings(phi):
        r2, c2 = (r, c + 1) if axis == 1 else (r + 1, c)
        g = np.zeros((r.size, 2))
        for rr, cc in ((r + 1, c + 1), (r2 + 1, c2 + 1)):           # padded indices of both pixels
            g[:, 0] += 0.25 * (P[rr, cc + 1] - P[rr, cc - 1])
            g[:, 1] += 0.25 * (P[rr + 1, cc] - P[rr - 1, cc])
        out.append(-g / np.maximum(np.linalg.norm(g, axis=1, keepdims=True), 1e-12))
    return np.concatenate(out)


def mask_contour(mask: np.ndarray) -> np.ndarray:
    """(P, 2) float outline points (pixel-edge midpoints) of a (H, W) bool mask, holes included."""
    return level_set_contour(signed_distance(np.asarray(mask, bool)))
