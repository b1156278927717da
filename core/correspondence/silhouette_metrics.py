"""Silhouette agreement: the IoU of a model mask with a segmentation, and the silhouette error over views."""

from __future__ import annotations

import numpy as np


def mask_iou(a: np.ndarray, b: np.ndarray) -> float:
    """Intersection over union of two (H, W) bool masks; 1.0 when both are empty."""
    a = np.asarray(a, bool)
    b = np.asarray(b, bool)
    if a.shape != b.shape:
        raise ValueError(f"mask_iou: mask shapes differ, {a.shape} vs {b.shape}")
    union = np.count_nonzero(a | b)
    return 1.0 if union == 0 else float(np.count_nonzero(a & b)) / union


def silhouette_error(ious: np.ndarray) -> float:
    """1 - mean IoU over the cameras that have a segmentation ((C,) IoUs, NaN where none); 1 when none has.

    The measure by which sampled poses, wind and tilt trials and start hypotheses are compared (paper §2.4)."""
    return float(1.0 - np.nanmean(ious)) if np.any(np.isfinite(ious)) else 1.0
