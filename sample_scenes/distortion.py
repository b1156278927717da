"""Lens distortion for renders: render an ideal pinhole image with overscan, then remap it. Pure numpy/cv2.

Blender renders no lens distortion. For a camera with distortion, the footage pixel (u, v) shows the
scene point whose ideal pinhole pixel is ``cam.undistort_pixels((u, v))``; that pixel is looked up
in a larger distortion-free render (same K, principal point shifted by the padding).
"""

from __future__ import annotations

from dataclasses import replace

import cv2
import numpy as np

from ..core.camera import Camera


def _pixel_grid(size: tuple[int, int]) -> np.ndarray:
    w, h = size
    u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
    return np.stack([u.ravel(), v.ravel()], axis=1)


def overscan_camera(cam: Camera) -> tuple[Camera, int]:
    """(distortion-free render camera, padding px): the render covers every ideal pixel the footage needs."""
    if not cam.has_distortion:
        return replace(cam, extra=dict(cam.extra)), 0
    w, h = cam.size
    border = np.concatenate([np.stack([np.arange(w), np.zeros(w)], 1), np.stack([np.arange(w), np.full(w, h - 1)], 1),
                             np.stack([np.zeros(h), np.arange(h)], 1), np.stack([np.full(h, w - 1), np.arange(h)], 1)])
    ideal = cam.undistort_pixels(border)
    need = max(0.0, -ideal.min(axis=0).min(), (ideal[:, 0] - (w - 1)).max(), (ideal[:, 1] - (h - 1)).max())
    pad = int(np.ceil(need)) + 2
    K = cam.K.copy()
    K[0, 2] += pad
    K[1, 2] += pad
    return replace(cam, K=K, dist=np.zeros(0), size=(w + 2 * pad, h + 2 * pad), extra=dict(cam.extra)), pad


def supersampled(cam: Camera, factor: int) -> Camera:
    """``cam`` at ``factor`` times the resolution; a factor x factor box average of its image is ``cam``'s.

    With pixel centres on integers, pixel u of ``cam`` covers pixels ``factor * u + (0 .. factor-1)``.
    """
    K = cam.K.copy()
    K[:2, :2] *= factor
    K[:2, 2] = factor * K[:2, 2] + (factor - 1) / 2.0
    return replace(cam, K=K, size=(cam.size[0] * factor, cam.size[1] * factor), extra=dict(cam.extra))


def distortion_maps(cam: Camera, pad: int) -> tuple[np.ndarray, np.ndarray]:
    """(h, w) float32 cv2.remap maps from the overscan render to the distorted footage of ``cam``."""
    w, h = cam.size
    ideal = cam.undistort_pixels(_pixel_grid(cam.size)) + pad
    return (ideal[:, 0].reshape(h, w).astype(np.float32), ideal[:, 1].reshape(h, w).astype(np.float32))


def apply_distortion(image: np.ndarray, maps: tuple[np.ndarray, np.ndarray] | None) -> np.ndarray:
    """Remap an overscan render (H, W[, C]) to the footage (h, w[, C]); ``None`` maps = no distortion."""
    if maps is None:
        return image
    return cv2.remap(image, maps[0], maps[1], interpolation=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
