"""Lens distortion for renders: render an ideal pinhole image with overscan, then remap it. Pure numpy/cv2.

Blender renders no lens distortion. For a camera with distortion, the footage pixel (u, v) shows the
scene point whose ideal pinhole pixel is ``cam.undistort_pixels((u, v))``; that pixel is looked up
in a larger distortion-free render (same K, principal point shifted by the padding): core/overlay/lens.py's
``overscan_camera`` and ``distortion_maps``, shared with the overlays.
"""

from __future__ import annotations

from dataclasses import replace

import cv2
import numpy as np

from ..core.camera import Camera
from ..core.overlay.lens import distortion_maps, overscan_camera  # noqa: F401  (the generator's lens, shared)


def supersampled(cam: Camera, factor: int) -> Camera:
    """``cam`` at ``factor`` times the resolution; a factor x factor box average of its image is ``cam``'s.

    With pixel centres on integers, pixel u of ``cam`` covers pixels ``factor * u + (0 .. factor-1)``.
    """
    K = cam.K.copy()
    K[:2, :2] *= factor
    K[:2, 2] = factor * K[:2, 2] + (factor - 1) / 2.0
    return replace(cam, K=K, size=(cam.size[0] * factor, cam.size[1] * factor), extra=dict(cam.extra))


def apply_distortion(image: np.ndarray, maps: tuple[np.ndarray, np.ndarray] | None) -> np.ndarray:
    """Remap an overscan render (H, W[, C]) to the footage (h, w[, C]); ``None`` maps = no distortion."""
    if maps is None:
        return image
    return cv2.remap(image, maps[0], maps[1], interpolation=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
