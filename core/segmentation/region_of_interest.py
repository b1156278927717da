"""Region of interest around a prior mask: bounding box grown by a margin, clipped to the image."""

from __future__ import annotations

import numpy as np


def mask_roi(mask: np.ndarray, margin: int, margin_fraction: float = 0.0) -> tuple[int, int, int, int] | None:
    """Bounding box of a (H, W) bool mask grown by ``max(margin, margin_fraction * box size)`` px.

    Returns:
        (x0, y0, x1, y1) half-open pixel bounds (slice ``[y0:y1, x0:x1]``), or None for an empty mask.
    """
    mask = np.asarray(mask, bool)
    rows = np.flatnonzero(mask.any(axis=1))
    if rows.size == 0:
        return None
    cols = np.flatnonzero(mask.any(axis=0))
    y0, y1 = int(rows[0]), int(rows[-1]) + 1
    x0, x1 = int(cols[0]), int(cols[-1]) + 1
    mx = max(int(margin), int(np.ceil(margin_fraction * (x1 - x0))))
    my = max(int(margin), int(np.ceil(margin_fraction * (y1 - y0))))
    h, w = mask.shape
    return max(0, x0 - mx), max(0, y0 - my), min(w, x1 + mx), min(h, y1 + my)
