"""Central finite differences of a 2-D level-set function at selected pixels (narrow band).

The function is held in an edge-padded array ``P`` of shape (h + 2, w + 2) so every pixel of the
original (h, w) grid has all 8 neighbours; pixels are addressed by flat indices into ``P`` and
``stride = w + 2``. Spacing is one pixel.
"""

from __future__ import annotations

import numpy as np


def pad_edge(phi: np.ndarray) -> np.ndarray:
    """(h, w) -> (h + 2, w + 2) float32 copy with replicated border (zero normal derivative)."""
    return np.pad(np.asarray(phi, np.float32), 1, mode="edge")


def refresh_padding(P: np.ndarray) -> None:
    """Re-replicate the border of a padded array in place after its interior changed."""
    P[0, :] = P[1, :]
    P[-1, :] = P[-2, :]
    P[:, 0] = P[:, 1]
    P[:, -1] = P[:, -2]


def interior_indices(shape: tuple[int, int], rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """Flat indices into the padded array of original pixels (rows, cols) of an (h, w) grid."""
    return (rows + 1) * (shape[1] + 2) + cols + 1


def stencil(idx: np.ndarray, stride: int) -> np.ndarray:
    """(9, n) flat padded indices of the 3x3 neighbourhoods of (n,) pixels ``idx``.

    Row order: centre, +x, −x, +y, −y, (+y+x), (+y−x), (−y+x), (−y−x).
    """
    offsets = np.array([0, 1, -1, stride, -stride, stride + 1, stride - 1, -stride + 1, -stride - 1])
    return idx[None, :] + offsets[:, None]


def gradient_from_values(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(∂x Φ, ∂y Φ) (n,) each from (9, n) stencil values (see ``stencil``)."""
    return 0.5 * (v[1] - v[2]), 0.5 * (v[3] - v[4])


def curvature_from_values(v: np.ndarray) -> np.ndarray:
    """div(∇Φ/|∇Φ|) (n,) in 1/px from (9, n) stencil values, clipped to ±1/px.

    Negative on the boundary of a convex object with Φ > 0 inside (−1/r for a disc of radius r).
    """
    px, py = gradient_from_values(v)
    pxx = v[1] - 2.0 * v[0] + v[2]
    pyy = v[3] - 2.0 * v[0] + v[4]
    pxy = 0.25 * (v[5] - v[6] - v[7] + v[8])
    px2 = px * px
    py2 = py * py
    g2 = px2 + py2
    k = (pxx * py2 - 2.0 * px * py * pxy + pyy * px2) / (g2 * np.sqrt(g2) + 1e-8)
    return np.clip(k, -1.0, 1.0)


def gradient_at(P: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(∂x Φ, ∂y Φ) (n,) each, at flat padded indices ``idx`` (n,)."""
    return gradient_from_values(P.ravel()[stencil(idx, P.shape[1])])


def curvature_at(P: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """div(∇Φ/|∇Φ|) (n,) in 1/px at flat padded indices ``idx`` (n,) (see ``curvature_from_values``)."""
    return curvature_from_values(P.ravel()[stencil(idx, P.shape[1])])


def curvature(phi: np.ndarray) -> np.ndarray:
    """(h, w) curvature div(∇Φ/|∇Φ|) of a whole (h, w) level-set function, 1/px (see ``curvature_at``)."""
    phi = np.asarray(phi, np.float32)
    rows, cols = np.indices(phi.shape)
    idx = interior_indices(phi.shape, rows.ravel(), cols.ravel())
    return curvature_at(pad_edge(phi), idx).reshape(phi.shape)
