"""Signed distance functions of binary masks and level-set re-initialisation.

Convention: positive inside, in pixels, with the zero level half-way between an inside and an outside
pixel centre, so a boundary pixel holds ±0.5 (Euclidean distance via cv2.distanceTransform, DIST_L2;
the precise mask by default, the faster 5x5 approximation, error < 2 %, for re-initialisation).
"""

from __future__ import annotations

import cv2
import numpy as np

from .finite_differences import gradient_at, interior_indices, pad_edge

_FAR = 1e4  # px, stands for "no pixel of the other region in the image"


def _distance_to_zero(nonzero: np.ndarray, precise: bool) -> np.ndarray:
    """(H, W) distance in px from each non-zero pixel to the nearest zero pixel (0 on zero pixels)."""
    if not nonzero.any():
        return np.zeros(nonzero.shape, np.float32)
    if nonzero.all():
        return np.full(nonzero.shape, _FAR, np.float32)
    return cv2.distanceTransform(nonzero.astype(np.uint8), cv2.DIST_L2,
                                 cv2.DIST_MASK_PRECISE if precise else cv2.DIST_MASK_5)


def signed_distance(mask: np.ndarray, precise: bool = True) -> np.ndarray:
    """(H, W) bool mask -> (H, W) float32 signed distance in px, > 0 inside, ±0.5 on boundary pixels."""
    mask = np.asarray(mask)
    if mask.ndim != 2:
        raise ValueError(f"signed_distance: mask must be 2-D (H, W), got shape {mask.shape}")
    inside = mask.astype(bool)
    d_in = _distance_to_zero(inside, precise)      # inside pixels: distance to the nearest outside pixel
    d_out = _distance_to_zero(~inside, precise)    # outside pixels: distance to the nearest inside pixel
    return np.where(inside, d_in - 0.5, 0.5 - d_out).astype(np.float32)


def reinitialize(phi: np.ndarray) -> np.ndarray:
    """Reset a level-set function (H, W) px to a signed distance function with the same zero level.

    Pixels next to the zero level (those the binary SDF sets to ±0.5) keep their sub-pixel position
    through the first-order estimate Φ/|∇Φ| (clipped to (0, 1] in magnitude), so a slowly moving front
    is not snapped back to the pixel grid; all other pixels get the (5x5-mask) binary signed distance.
    """
    phi = np.asarray(phi, dtype=np.float32)
    sdf = signed_distance(phi > 0, precise=False)
    rows, cols = np.nonzero(np.abs(sdf) < 1.0)
    gx, gy = gradient_at(pad_edge(phi), interior_indices(phi.shape, rows, cols))
    v = phi[rows, cols]
    local = v / np.maximum(np.sqrt(gx * gx + gy * gy), 0.5)
    sdf[rows, cols] = np.where(v > 0, np.clip(local, 1e-3, 1.0), np.clip(local, -1.0, -1e-3))
    return sdf
