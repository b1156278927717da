"""Foreground masks of one view: the difference from its clean background plate, and the level-set
segmentation with the projected model as shape prior (paper §2.2)."""

from __future__ import annotations

from typing import Sequence

import cv2
import numpy as np

from .levelset import segment
from .params import LevelSetParams


def plate_difference(image: np.ndarray, plate: np.ndarray) -> np.ndarray:
    """(H, W) uint8 largest absolute channel difference of a (H, W, 3) uint8 image from its clean plate."""
    d = cv2.absdiff(np.asarray(image, np.uint8), np.asarray(plate, np.uint8))
    return np.maximum(np.maximum(d[..., 0], d[..., 1]), d[..., 2])


def foreground_mask(image: np.ndarray, plate: np.ndarray | None, threshold: float = 18.0,
                    min_blob_fraction: float = 0.05) -> np.ndarray | None:
    """(H, W) bool pixels that differ from the clean plate by more than ``threshold`` in some channel,
    without specks (3x3 opening) and without blobs smaller than ``min_blob_fraction`` of the largest
    (legs may be separate blobs). None without a plate."""
    if plate is None:
        return None
    diff = plate_difference(image, plate)
    mask = cv2.morphologyEx((diff > threshold).astype(np.uint8), cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask)
    if n <= 1:
        return mask.astype(bool)
    areas = stats[1:, cv2.CC_STAT_AREA]
    keep = np.flatnonzero(areas >= min_blob_fraction * areas.max()) + 1
    return np.isin(labels, keep)


def foreground_masks(images: Sequence[np.ndarray | None], plates: Sequence[np.ndarray | None] | None
                     ) -> list[np.ndarray | None] | None:
    """One :func:`foreground_mask` per camera (None where the image or the plate is missing); None without plates."""
    if plates is None:
        return None
    return [None if im is None or pl is None else foreground_mask(im, pl) for im, pl in zip(images, plates)]


def segment_mask(image: np.ndarray, prior_mask: np.ndarray, plate: np.ndarray | None,
                 level_set: LevelSetParams | None) -> np.ndarray:
    """(H, W) bool segmentation of one (H, W, 3) uint8 view: the level set (paper §2.2) with the (H, W) bool
    ``prior_mask`` (the projected model) as shape prior, or with ``level_set`` None the plate difference
    (:func:`foreground_mask`; needs the plate)."""
    if level_set is not None:
        return segment(image, prior_mask, level_set, plate=plate).mask
    mask = foreground_mask(image, plate)
    if mask is None:
        raise ValueError("segmenting by the plate difference alone needs a background plate")
    return mask
