"""Silhouette agreement measures: IoU, XOR error over views, symmetric mean contour distance."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.spatial import cKDTree


def _same_shape(a: np.ndarray, b: np.ndarray, what: str) -> None:
    if a.shape != b.shape:
        raise ValueError(f"{what}: mask shapes differ, {a.shape} vs {b.shape}")


def mask_iou(a: np.ndarray, b: np.ndarray) -> float:
    """Intersection over union of two (H, W) bool masks; 1.0 when both are empty."""
    a = np.asarray(a, bool)
    b = np.asarray(b, bool)
    _same_shape(a, b, "mask_iou")
    union = np.count_nonzero(a | b)
    return 1.0 if union == 0 else float(np.count_nonzero(a & b)) / union


def silhouette_error(model_masks: Sequence[np.ndarray], image_masks: Sequence[np.ndarray]) -> float:
    """Σ_views |model XOR image| / Σ_views |model ∪ image| in [0, 1] (0 = perfect; 1 − IoU for one view).

    Used to pick the best of several sampled poses (paper §2.4); pooling over views weights each view
    by its silhouette size.
    """
    if len(model_masks) != len(image_masks) or not len(model_masks):
        raise ValueError(f"silhouette_error: need the same non-zero number of model and image masks, got "
                         f"{len(model_masks)} and {len(image_masks)}")
    xor = union = 0
    for i, (m, s) in enumerate(zip(model_masks, image_masks)):
        m = np.asarray(m, bool)
        s = np.asarray(s, bool)
        _same_shape(m, s, f"silhouette_error view {i}")
        xor += np.count_nonzero(m ^ s)
        union += np.count_nonzero(m | s)
    return 0.0 if union == 0 else xor / union


def mean_contour_distance(points_a: np.ndarray, points_b: np.ndarray) -> float:
    """Symmetric mean nearest-point distance in px between two (N, 2) / (M, 2) contour point sets.

    ½ (mean_a min_b |a − b| + mean_b min_a |a − b|); inf if either set is empty.
    """
    a = np.asarray(points_a, float).reshape(-1, 2)
    b = np.asarray(points_b, float).reshape(-1, 2)
    if not len(a) or not len(b):
        return float("inf")
    da, _ = cKDTree(b).query(a)
    db, _ = cKDTree(a).query(b)
    return 0.5 * (float(da.mean()) + float(db.mean()))
