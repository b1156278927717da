"""Conversion of OpenCV-decoded pixels (BGR, any depth) to (H, W, 3) uint8 RGB."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from .footage_errors import FootageError


def to_rgb8(image: np.ndarray, path: Path, index: int | None = None) -> np.ndarray:
    """(H, W, 3) uint8 RGB from an OpenCV image (BGR / BGRA / grey; uint8, uint16 or float).

    uint16 is scaled by 1/257; float images (EXR, linear) are clipped to [0, 1] and scaled by 255,
    without tone mapping. ``path`` / ``index`` only name the source in errors.
    """
    where = f"{path}" + ("" if index is None else f" frame {index}")
    if image.ndim == 2:
        image = image[:, :, None]
    if image.ndim != 3 or image.shape[2] not in (1, 3, 4):
        raise FootageError(f"{where}: unsupported pixel layout {image.shape}")
    if image.dtype == np.uint8:
        pass
    elif image.dtype == np.uint16:
        image = ((image.astype(np.uint32) + 128) // 257).astype(np.uint8)
    elif np.issubdtype(image.dtype, np.floating):
        image = np.round(np.clip(np.nan_to_num(image, nan=0.0), 0.0, 1.0) * 255.0).astype(np.uint8)
    else:
        raise FootageError(f"{where}: unsupported pixel type {image.dtype}")
    channels = image.shape[2]
    if channels == 1:
        return np.ascontiguousarray(np.repeat(image, 3, axis=2))
    code = cv2.COLOR_BGRA2RGB if channels == 4 else cv2.COLOR_BGR2RGB
    return cv2.cvtColor(image, code)
