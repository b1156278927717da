"""Distort a distortion-free render into a camera's image: overscan pinhole camera + cv2.remap maps.

Renderers (Blender) have no lens distortion. The distorted pixel (u, v) of ``camera`` shows the scene
point whose ideal pinhole pixel is ``camera.undistort_pixels((u, v))``; that position is looked up in a
larger render of the same K with the principal point shifted by ``pad`` pixels (overscan), so the whole
distorted image is covered. (The take generator's sample_scenes/distortion.py uses the same method.)
"""

from __future__ import annotations

from dataclasses import replace

import cv2
import numpy as np

from ..camera import Camera

MAX_PAD_FACTOR = 1.0  # refuse overscan renders wider than three times the image


def pixel_grid(size: tuple[int, int]) -> np.ndarray:
    """(h * w, 2) pixel centres (u, v) of a (w, h) image, row by row."""
    w, h = size
    u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
    return np.stack([u.ravel(), v.ravel()], axis=1)


def overscan_camera(camera: Camera) -> tuple[Camera, int]:
    """(distortion-free camera to render, padding in px) covering every ideal pixel ``camera`` needs.

    Raises ValueError naming the camera when its border pixels have no undistorted position (a lens
    model folding over inside the image) or the render would be more than three times the image's size
    (a wide fisheye).
    """
    if not camera.has_distortion:
        return replace(camera, extra=dict(camera.extra)), 0
    w, h = camera.size
    border = np.concatenate([np.stack([np.arange(w), np.zeros(w)], 1), np.stack([np.arange(w), np.full(w, h - 1)], 1),
                             np.stack([np.zeros(h), np.arange(h)], 1), np.stack([np.full(h, w - 1), np.arange(h)], 1)])
    ideal = camera.undistort_pixels(border)
    if not np.all(np.isfinite(ideal)):
        raise ValueError(f"camera '{camera.name}': dist cannot be inverted at the image border (the lens model "
                         f"folds over, or a fisheye sees 90 deg off axis); no pinhole render can cover it")
    need = max(0.0, -ideal.min(axis=0).min(), (ideal[:, 0] - (w - 1)).max(), (ideal[:, 1] - (h - 1)).max())
    pad = int(np.ceil(need)) + 2
    if pad > MAX_PAD_FACTOR * max(w, h):
        raise ValueError(f"camera '{camera.name}': dist needs a {w + 2 * pad}x{h + 2 * pad} pinhole render to cover "
                         f"its {w}x{h} image (field of view too wide for a pinhole render); use the fast method")
    K = camera.K.copy()
    K[0, 2] += pad
    K[1, 2] += pad
    return replace(camera, K=K, dist=np.zeros(0), size=(w + 2 * pad, h + 2 * pad), extra=dict(camera.extra)), pad


def distortion_maps(camera: Camera, pad: int) -> tuple[np.ndarray, np.ndarray]:
    """(h, w) float32 x and y cv2.remap maps from the overscan render into ``camera``'s distorted image."""
    w, h = camera.size
    ideal = camera.undistort_pixels(pixel_grid(camera.size)) + pad
    ideal = np.where(np.isfinite(ideal), ideal, -1e6)  # unreachable pixels sample the (transparent) border
    return ideal[:, 0].reshape(h, w).astype(np.float32), ideal[:, 1].reshape(h, w).astype(np.float32)


def distort_render(image: np.ndarray, maps: tuple[np.ndarray, np.ndarray] | None) -> np.ndarray:
    """Remap an overscan render (H, W[, C]) into the distorted image (h, w[, C]); ``None`` maps = as is.

    Bilinear; outside the render is 0 (premultiply colours by alpha before remapping RGBA).
    """
    if maps is None:
        return image
    return cv2.remap(image, maps[0], maps[1], interpolation=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                     borderValue=0)
