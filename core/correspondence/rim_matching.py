"""Rim-to-contour correspondences for the silhouette ICP (paper §2.3-2.4), both directions.

Each pair is (model vertex, target pixel); the target pixels become Plücker lines
(``target_lines.LineCorrespondences.from_pixels``, through ``Camera.pixel_plucker``) and the pose solver asks the
vertex to lie on them.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .robust_weights import huber_weights
from .view_target import ViewTarget


def match_rim_to_contour(rim_idx: np.ndarray, rim_uv: np.ndarray, target: ViewTarget, max_points: int,
                         symmetric: bool = True) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rim points to the segmented edge (along the edge's normal, by its signed distance), plus the
    symmetric direction: edge points to their nearest rim point, the target moved onto the edge's
    tangent line so that sparse rim points are not dragged along the contour (point-to-line ICP).

    Args:
        rim_idx: (K,) model vertex indices of the projected rim; rim_uv: (K, 2) their pixels (u, v).
        target: the segmented view.
        max_points: at most this many rim points and this many contour points are used (uniformly subsampled).
        symmetric: also match contour points to their nearest rim point (stops the model shrinking inside).

    Returns:
        model vertex indices (M,), target pixels (M, 2), robust weights (M,) (Huber at 2 px, zero beyond
        an outlier distance of max(15 px, 3 x the median)).
    """
    if target.contour.size == 0 or rim_idx.size == 0:
        return np.zeros(0, int), np.zeros((0, 2)), np.zeros(0)
    if rim_idx.size > max_points:
        sel = np.linspace(0, rim_idx.size - 1, max_points).round().astype(int)
        rim_idx, rim_uv = rim_idx[sel], rim_uv[sel]
    d, n = target.sample(rim_uv)
    idx, tgt, dist = [rim_idx], [rim_uv - d[:, None] * n], [np.abs(d)]
    if symmetric:
        k = np.arange(len(target.contour))
        if k.size > max_points:
            k = np.linspace(0, k.size - 1, max_points).round().astype(int)
        gap, j = cKDTree(rim_uv).query(target.contour[k])
        nk = target.contour_normals[k]
        off = np.einsum("ij,ij->i", target.contour[k] - rim_uv[j], nk)
        idx.append(rim_idx[j])
        tgt.append(rim_uv[j] + off[:, None] * nk)
        dist.append(gap)
    idx, tgt, dist = np.concatenate(idx), np.concatenate(tgt), np.concatenate(dist)
    cutoff = max(15.0, 3.0 * float(np.median(dist)))
    step = np.linalg.norm(tgt - np.concatenate([rim_uv, rim_uv[j]]) if symmetric else tgt - rim_uv, axis=1)
    weights = huber_weights(step, 2.0)
    weights[dist > cutoff] = 0.0
    return idx, tgt, weights
