"""M-estimator weights for correspondence distances (px).

Huber: w = min(1, k / |r|) (never zero by itself; the matching adds an outlier cutoff).
"""

from __future__ import annotations

import numpy as np


def huber_weights(residuals: np.ndarray, k: float) -> np.ndarray:
    """(K,) Huber weights min(1, k / |r|) of (K,) residuals for the threshold k (> 0)."""
    r = np.abs(np.asarray(residuals, float))
    return np.minimum(1.0, k / np.maximum(r, 1e-300))
