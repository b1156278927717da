"""Image size when a format does not store it: estimated from the principal point."""

from __future__ import annotations

import numpy as np

# Common video / sensor sizes (pixels) that an estimate within SNAP_FRACTION snaps to.
STANDARD_SIZES = (240, 320, 360, 480, 540, 576, 600, 640, 720, 768, 800, 960, 1024, 1080, 1088, 1200,
                  1280, 1440, 1520, 1600, 1920, 2048, 2160, 2560, 2704, 2880, 3840, 4096)
SNAP_FRACTION = 0.01


def size_from_principal_point(K: np.ndarray) -> tuple[int, int]:
    """(w, h) pixels guessed from a (3, 3) K, assuming a roughly centred principal point.

    Per axis: the even size nearest ``2 c + 0.5`` (halfway between the conventions
    ``c = (w - 1) / 2`` and ``c = w / 2``, so both give w back), then the nearest of
    `STANDARD_SIZES` if that is within `SNAP_FRACTION` (1 %).
    """
    w, h = (_snap(max(2, 2 * int(np.floor((2 * float(c) + 0.5) / 2 + 0.5)))) for c in (K[0, 2], K[1, 2]))
    return w, h


def _snap(n: int) -> int:
    best = min(STANDARD_SIZES, key=lambda s: abs(s - n))
    return best if abs(best - n) <= SNAP_FRACTION * best else n
