"""Robust scale and M-estimator weights for correspondence distances (px).

- scale: σ̂ = 1.4826 · median(|r|) (the MAD of a zero-median residual; equals σ for Gaussian residuals
  of one signed component), floored so a near-perfect fit does not turn pixel noise into outliers.
- Tukey biweight: w = (1 − (r / c)²)² for |r| < c, else 0 (hard rejection beyond the cutoff c).
- Huber: w = min(1, k / |r|) (never zero by itself; combine with a cutoff).
"""

from __future__ import annotations

import numpy as np

ROBUST_KINDS = ("tukey", "huber")


def robust_scale(residuals: np.ndarray, floor: float) -> float:
    """1.4826 · median |residuals| (px), at least ``floor``; ``floor`` for an empty array."""
    r = np.abs(np.asarray(residuals, float))
    if r.size == 0:
        return float(floor)
    return float(max(1.4826 * np.median(r), floor))


def tukey_weights(residuals: np.ndarray, cutoff: float) -> np.ndarray:
    """(K,) Tukey biweights in [0, 1] of (K,) residuals for the cutoff c (> 0)."""
    u = np.abs(np.asarray(residuals, float)) / cutoff
    return np.where(u < 1.0, (1.0 - u * u) ** 2, 0.0)


def huber_weights(residuals: np.ndarray, k: float) -> np.ndarray:
    """(K,) Huber weights min(1, k / |r|) of (K,) residuals for the threshold k (> 0)."""
    r = np.abs(np.asarray(residuals, float))
    return np.minimum(1.0, k / np.maximum(r, 1e-300))


def robust_weights(residuals: np.ndarray, kind: str, scale: float, cutoff: float) -> np.ndarray:
    """(K,) weights: Tukey with cutoff ``cutoff``, or Huber with k = 1.345·scale and zero beyond ``cutoff``."""
    if kind == "tukey":
        return tukey_weights(residuals, cutoff)
    if kind == "huber":
        r = np.abs(np.asarray(residuals, float))
        return np.where(r < cutoff, huber_weights(r, 1.345 * scale), 0.0)
    raise ValueError(f"robust weight kind {kind!r} unknown; expected one of {ROBUST_KINDS}")
