"""Composite an RGBA render of the model (undistorted overscan) over one camera's footage."""

from __future__ import annotations

import cv2
import numpy as np

from ..camera import Camera
from .draw import ViewOverlay, check_image
from .lens import distort_render

MASK_COVERAGE = 0.5  # a pixel is in the model's mask when the render covers at least half of it


def composite_render(footage: np.ndarray, render_rgba: np.ndarray, camera: Camera,
                     maps: tuple[np.ndarray, np.ndarray] | None, alpha: float = 0.6,
                     outline: tuple[int, int, int] | None = (255, 255, 255)) -> ViewOverlay:
    """Blend a render over ``footage``.

    Args:
        footage: (h, w, 3) uint8 RGB of ``camera``.
        render_rgba: (H, W, 4) uint8 RGBA, straight (unassociated) alpha, the distortion-free overscan
            render (or (h, w, 4) when ``maps`` is None).
        maps: ``lens.distortion_maps`` of the camera, None without distortion.
        alpha: 0-1 opacity of the model over the footage.
        outline: RGB of the silhouette outline drawn opaque, None for none.
    Returns:
        the overlay; ``mask`` = coverage >= 0.5 after distortion, ``labels`` = mask as 1.
    """
    img = check_image(footage, camera)
    if not 0.0 <= alpha <= 1.0:
        raise ValueError(f"camera '{camera.name}': alpha must be in [0, 1], got {alpha!r}")
    rgba = np.asarray(render_rgba)
    if rgba.ndim != 3 or rgba.shape[2] != 4 or rgba.dtype != np.uint8:
        raise ValueError(f"camera '{camera.name}': render must be (H, W, 4) uint8 RGBA, got {rgba.shape} {rgba.dtype}")
    a = rgba[..., 3:4].astype(np.float32) / 255.0
    premultiplied = np.concatenate([rgba[..., :3].astype(np.float32) * a, a], axis=2)
    warped = distort_render(premultiplied, maps)
    w, h = camera.size
    if warped.shape[:2] != (h, w):
        raise ValueError(f"camera '{camera.name}': render is {warped.shape[1]}x{warped.shape[0]} after distortion, "
                         f"the camera is {w}x{h}")
    cover = np.clip(warped[..., 3:4], 0.0, 1.0)
    out = img.astype(np.float32) * (1.0 - alpha * cover) + alpha * warped[..., :3]
    out = np.clip(np.round(out), 0, 255).astype(np.uint8)
    mask = cover[..., 0] >= MASK_COVERAGE
    if outline is not None:
        contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_LIST, cv2.CHAIN_APPROX_NONE)
        cv2.drawContours(out, contours, -1, tuple(int(c) for c in outline), 1, cv2.LINE_8)
    return ViewOverlay(image=out, mask=mask, labels=mask.astype(np.uint8))
