"""Bring a decoded frame to its camera's calibrated image size."""

from __future__ import annotations

import numpy as np


def fit_to_calibration(image: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """(h, w, 3) frame -> (H, W, 3) with (W, H) = ``size``, aligned at the top-left corner.

    A video narrower or shorter than its calibration (the Pose2Sim demo's 1080-wide videos against a
    1088-wide calibration) keeps its pixels where the calibration expects them and is padded with
    edge pixels; a larger one is cropped. Same-size frames are returned as they are.
    """
    w, h = size
    ih, iw = image.shape[:2]
    if (iw, ih) == (w, h):
        return image
    out = image[:h, :w]
    pad_h, pad_w = h - out.shape[0], w - out.shape[1]
    if pad_h > 0 or pad_w > 0:
        out = np.pad(out, ((0, max(pad_h, 0)), (0, max(pad_w, 0)), (0, 0)), mode="edge")
    return out
