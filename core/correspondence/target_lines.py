"""Plücker lines (paper eq. 6) of correspondence target pixels, per camera, for the pose solver."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..camera import Camera
from .rim_matching import Correspondences


def target_lines(corr: Correspondences, cameras: Sequence[Camera]) -> tuple[np.ndarray, np.ndarray]:
    """(K, 3) unit directions n and (K, 3) moments m = c x n of the rays through ``corr.target_uv``.

    Each pair uses its own camera (``corr.camera`` indexes ``cameras``); target pixels are undistorted.
    """
    n = np.zeros((len(corr), 3))
    m = np.zeros((len(corr), 3))
    for ci in np.unique(corr.camera):
        if not 0 <= ci < len(cameras):
            raise ValueError(f"target_lines: correspondence camera index {ci} but {len(cameras)} cameras given")
        sel = corr.camera == ci
        n[sel], m[sel] = cameras[ci].pixel_plucker(corr.target_uv[sel])
    return n, m
