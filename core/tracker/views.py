"""Per-camera observations for the tracker: segmentation targets and rim-to-edge matching.

The model's own masks and rims come from core/silhouette (``BodyModel.renderer``).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from scipy.spatial import cKDTree

from ..correspondence import huber_weights
from ..segmentation import segment


@dataclass
class ViewTarget:
    """A segmented view, prepared for matching.

    Attributes:
        mask: (H, W) bool segmented subject.
        sdf: (H, W) float32 signed distance to the mask's edge, px (negative inside); the edge lies
            half-way between inside and outside pixel centres, so bilinear samples are sub-pixel.
        normal: (H, W, 2) float32 unit outward normal (the gradient of ``sdf``).
        contour: (K, 2) points on the edge (boundary pixel centres moved onto the zero level), (u, v) px.
        contour_normals: (K, 2) their outward normals.
    """

    mask: np.ndarray
    sdf: np.ndarray
    normal: np.ndarray
    contour: np.ndarray
    contour_normals: np.ndarray

    def sample(self, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Bilinear ``sdf`` (N,) and unit ``normal`` (N, 2) at pixels (N, 2) (clamped to the image)."""
        h, w = self.mask.shape
        u = np.clip(uv[:, 0], 0, w - 1.000001)
        v = np.clip(uv[:, 1], 0, h - 1.000001)
        u0, v0 = np.floor(u).astype(int), np.floor(v).astype(int)
        fu, fv = (u - u0)[:, None], (v - v0)[:, None]

        def lerp(a):
            a = a.reshape(h, w, -1)
            return ((a[v0, u0] * (1 - fu) + a[v0, u0 + 1] * fu) * (1 - fv)
                    + (a[v0 + 1, u0] * (1 - fu) + a[v0 + 1, u0 + 1] * fu) * fv)

        d = lerp(self.sdf)[:, 0]
        n = lerp(self.normal)
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-9)
        return d, n


def target_from_mask(mask: np.ndarray) -> ViewTarget:
    """Prepare a segmentation mask for matching: signed distance, normals and edge points."""
    mask = np.asarray(mask, bool)
    m8 = mask.astype(np.uint8)
    d_out = cv2.distanceTransform(1 - m8, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)  # outside: to inside centres
    d_in = cv2.distanceTransform(m8, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)  # inside: to outside centres
    sdf = np.where(mask, 0.5 - d_in, d_out - 0.5).astype(np.float32)
    gu = cv2.Sobel(sdf, cv2.CV_32F, 1, 0, ksize=3)
    gv = cv2.Sobel(sdf, cv2.CV_32F, 0, 1, ksize=3)
    length = np.maximum(np.sqrt(gu * gu + gv * gv), 1e-6)
    normal = np.stack([gu / length, gv / length], axis=2)
    boundary = m8 - cv2.erode(m8, np.ones((3, 3), np.uint8), borderType=cv2.BORDER_CONSTANT, borderValue=0)
    vs, us = np.nonzero(boundary)
    t = ViewTarget(mask=mask, sdf=sdf, normal=normal, contour=np.zeros((0, 2)), contour_normals=np.zeros((0, 2)))
    if us.size:
        p = np.stack([us, vs], axis=1).astype(np.float64)
        d, n = t.sample(p)
        t.contour = p - d[:, None] * n
        t.contour_normals = n
    return t


def segment_mask(image: np.ndarray, prior_mask: np.ndarray, plate: np.ndarray | None, settings) -> np.ndarray:
    """(H, W) bool level-set segmentation of one view with the projected model as shape prior (or the plate
    difference with ``settings.segment`` off)."""
    if settings.segment:
        return segment(image, prior_mask, settings.segmentation, plate=plate).mask
    mask = foreground_mask(image, plate)
    if mask is None:
        raise ValueError("segment=False needs a background plate")
    return mask


def segment_view(image: np.ndarray, prior_mask: np.ndarray, plate: np.ndarray | None, settings) -> ViewTarget:
    """Level-set segmentation of one view with the projected model as shape prior."""
    return target_from_mask(segment_mask(image, prior_mask, plate, settings))


def plate_difference(image: np.ndarray, plate: np.ndarray) -> np.ndarray:
    """(H, W) uint8 largest absolute channel difference of a (H, W, 3) uint8 image from its clean plate."""
    d = cv2.absdiff(np.asarray(image, np.uint8), np.asarray(plate, np.uint8))
    return np.maximum(np.maximum(d[..., 0], d[..., 1]), d[..., 2])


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


def match(rim_idx: np.ndarray, rim_uv: np.ndarray, target: ViewTarget, settings) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rim points to the segmented edge (along the edge's normal, by its signed distance), plus the
    symmetric direction: edge points to their nearest rim point, the target moved onto the edge's
    tangent line so that sparse rim points are not dragged along the contour (point-to-line ICP).

    Returns:
        model vertex indices (M,), target pixels (M, 2), robust weights (M,) (Huber at 2 px, zero beyond
        an outlier distance of max(15 px, 3 x the median)).
    """
    if target.contour.size == 0 or rim_idx.size == 0:
        return np.zeros(0, int), np.zeros((0, 2)), np.zeros(0)
    if rim_idx.size > settings.max_points_per_view:
        sel = np.linspace(0, rim_idx.size - 1, settings.max_points_per_view).round().astype(int)
        rim_idx, rim_uv = rim_idx[sel], rim_uv[sel]
    d, n = target.sample(rim_uv)
    idx, tgt, dist = [rim_idx], [rim_uv - d[:, None] * n], [np.abs(d)]
    if settings.symmetric:
        k = np.arange(len(target.contour))
        if k.size > settings.max_points_per_view:
            k = np.linspace(0, k.size - 1, settings.max_points_per_view).round().astype(int)
        gap, j = cKDTree(rim_uv).query(target.contour[k])
        nk = target.contour_normals[k]
        off = np.einsum("ij,ij->i", target.contour[k] - rim_uv[j], nk)
        idx.append(rim_idx[j])
        tgt.append(rim_uv[j] + off[:, None] * nk)
        dist.append(gap)
    idx, tgt, dist = np.concatenate(idx), np.concatenate(tgt), np.concatenate(dist)
    cutoff = max(15.0, 3.0 * float(np.median(dist)))
    step = np.linalg.norm(tgt - np.concatenate([rim_uv, rim_uv[j]]) if settings.symmetric else tgt - rim_uv, axis=1)
    weights = huber_weights(step, 2.0)
    weights[dist > cutoff] = 0.0
    return idx, tgt, weights
