"""Broken views: an image that no longer shows its clean plate's scene (a broken grab, a flash, a covered
lens, a moved camera) tells nothing about the subject and is left out of the frame."""

from __future__ import annotations

import cv2
import numpy as np

from .foreground import plate_difference


def broken_view(image: np.ndarray, plate: np.ndarray | None, fraction: float, threshold: float = 18.0) -> bool:
    """Whether the view shows the plate's scene at all (False: a broken grab, a flash, a covered lens, a
    moved camera): such a view tells nothing about the subject. False without a plate.

    Broken when more than ``fraction`` of the plate's textured neighbourhoods no longer correlate with the
    image (:func:`structure_changed`; a wrong row stride shears the whole scene: 0.80-0.90 of them on the
    degraded walk's corrupted frames, 0.17-0.36 on its other frames with their impulse noise and boxes,
    0.08-0.13 on clean frames), or when more than ``fraction`` of the pixels differ from the plate by more than
    ``threshold`` after a 5x5 median (plates without texture; 25 % impulse noise alone changes a quarter).
    """
    if plate is None or fraction >= 1.0:
        return False
    if structure_changed(image, plate) > fraction:
        return True
    return float((cv2.medianBlur(plate_difference(image, plate), 5) > threshold).mean()) > fraction


def structure_changed(image: np.ndarray, plate: np.ndarray, window: int = 15, min_std: float = 2.0,
                      min_correlation: float = 0.5) -> float:
    """Share of the plate's textured ``window`` x ``window`` neighbourhoods (grey standard deviation above
    ``min_std``) whose normalised cross-correlation with the image (5x5 median-filtered against impulse noise)
    is below ``min_correlation``: the subject and occluders cover some, a sheared or replaced image nearly all.
    Invariant to gain and offset (exposure). 0 when the plate has no texture."""
    gp, mp, var_p, textured = _plate_statistics(plate, window, min_std)
    if not textured.any():
        return 0.0
    gi = cv2.medianBlur(_grey(image).astype(np.uint8), 5).astype(np.float32)
    mi = _box(gi, window)
    var_i = _box(gi * gi, window) - mi * mi
    ncc = (_box(gi * gp, window) - mi * mp) / np.sqrt(np.maximum(var_i, 1e-6) * np.maximum(var_p, 1e-6))
    return float((ncc[textured] < min_correlation).mean())


def _grey(a: np.ndarray) -> np.ndarray:
    """(H, W) float32 mean of the channels (or the image itself when it has none)."""
    return a.astype(np.float32).mean(axis=2) if a.ndim == 3 else a.astype(np.float32)


def _box(a: np.ndarray, window: int) -> np.ndarray:
    return cv2.boxFilter(a, -1, (window, window))


_PLATE_CACHE: dict[tuple[int, int, float], tuple[np.ndarray, tuple]] = {}
_PLATE_CACHE_SIZE = 16


def _plate_statistics(plate: np.ndarray, window: int, min_std: float) -> tuple:
    """The plate's grey image, its local means and variances and the textured mask, computed once per plate
    array (a take's plates are the same arrays every frame; held here so that their ids stay theirs)."""
    key = (id(plate), window, min_std)
    hit = _PLATE_CACHE.get(key)
    if hit is not None and hit[0] is plate:
        return hit[1]
    gp = _grey(plate)
    mp = _box(gp, window)
    var_p = _box(gp * gp, window) - mp * mp
    stats = (gp, mp, var_p, var_p > min_std ** 2)
    if len(_PLATE_CACHE) >= _PLATE_CACHE_SIZE:
        _PLATE_CACHE.pop(next(iter(_PLATE_CACHE)))
    _PLATE_CACHE[key] = (plate, stats)
    return stats
