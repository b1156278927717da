"""Sub-pixel contour points of a segmentation: the zero level of Φ between 4-adjacent pixels.

Wherever Φ changes sign between two horizontally or vertically adjacent pixel centres, the crossing is
interpolated linearly. For a binary mask (Φ = ±0.5, see ``signed_distance``) the points are the
midpoints of the pixel edges between inside and outside, i.e. the outline of the pixelised region.
Points are spaced at most one pixel apart along the contour.
"""

from __future__ import annotations

import numpy as np

from ..segmentation.signed_distance import signed_distance


def level_set_contour(phi: np.ndarray) -> np.ndarray:
    """(P, 2) float (u, v) pixel positions of the zero crossings of a (H, W) level-set function (> 0 inside)."""
    phi = np.asarray(phi, np.float64)
    if phi.ndim != 2:
        raise ValueError(f"level_set_contour: phi must be 2-D (H, W), got shape {phi.shape}")
    inside = phi > 0
    out = []
    for axis in (1, 0):
        a = phi[:, :-1] if axis == 1 else phi[:-1, :]
        b = phi[:, 1:] if axis == 1 else phi[1:, :]
        ia = inside[:, :-1] if axis == 1 else inside[:-1, :]
        ib = inside[:, 1:] if axis == 1 else inside[1:, :]
        r, c = np.nonzero(ia != ib)
        fa, fb = a[r, c], b[r, c]
        t = fa / (fa - fb)
        if axis == 1:
            out.append(np.stack([c + t, r.astype(float)], axis=1))
        else:
            out.append(np.stack([c.astype(float), r + t], axis=1))
    return np.concatenate(out)


def mask_contour(mask: np.ndarray) -> np.ndarray:
    """(P, 2) float outline points (pixel-edge midpoints) of a (H, W) bool mask, holes included."""
    return level_set_contour(signed_distance(np.asarray(mask, bool)))
