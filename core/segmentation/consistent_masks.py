"""Consistent foreground for the first frame: what the next frames or the other views do not confirm is
not the subject.

The first-frame search starts from plate-difference masks; occluders, clutter and noise blobs (the paper's
random boxes) shift the silhouettes' centre and mislead the fit. Two tests remove them:

- in time (:func:`temporal_vote`): the subject moves a few pixels between frames, a transient blob does not
  stay; a pixel is kept when the next frames have foreground within a few pixels of it;
- across views (:func:`hull_masks`): a coarse visual hull (voxels whose projection is foreground in every
  camera that sees them) keeps only what all views agree on; each view's mask is cut to its projection.
"""

from __future__ import annotations

from typing import Sequence

import cv2
import numpy as np

from ..camera import Camera, intersect_rays


def temporal_vote(masks: Sequence[np.ndarray | None], later: Sequence[Sequence[np.ndarray | None]],
                  radius_fraction: float = 0.025) -> list[np.ndarray | None]:
    """Each camera's (H, W) bool mask kept where every later frame's mask (dilated by ``radius_fraction``
    of the image height, the subject's motion between frames) is foreground too. A later mask that is
    missing, empty or covers more than half the image (a broken frame) does not vote."""
    out = []
    for ci, mask in enumerate(masks):
        if mask is None:
            out.append(None)
            continue
        r = max(1, int(round(radius_fraction * mask.shape[0])))
        kept = mask.copy()
        for frame_masks in later:
            m = frame_masks[ci] if ci < len(frame_masks) else None
            if m is None or not m.any() or m.mean() > 0.5:
                continue
            kept &= cv2.dilate(m.astype(np.uint8), _disk(r)).astype(bool)
        out.append(kept if kept.any() else mask)
    return out


def capture_volume(cameras: Sequence[Camera], reach: float = 0.7) -> tuple[np.ndarray, np.ndarray]:
    """((3,), (3,)) lower and upper corners of the box the cameras look into, metres: centred on the
    least-squares meeting point of their optical axes, half-size ``reach`` times their mean distance to it."""
    centres = np.array([c.center for c in cameras])
    centre = intersect_rays(centres, np.array([c.optical_axis for c in cameras]))
    half = reach * float(np.mean(np.linalg.norm(centres - centre, axis=1)))
    return centre - half, centre + half


def _views_agree(cameras: Sequence[Camera], distances: Sequence[np.ndarray], points: np.ndarray,
                 half_size: float, min_views: int) -> np.ndarray:
    """(K,) bool: for every camera that sees a point, foreground lies within the projected half-diagonal of
    its voxel (``half_size`` m; 0 = the point's own pixel), and at least ``min_views`` cameras see it.
    ``distances``: per camera, each pixel's distance to the nearest foreground pixel (0 on foreground)."""
    seen = np.zeros(len(points), int)
    ok = np.ones(len(points), bool)
    for cam, dist in zip(cameras, distances):
        uv, inside, depth = _pixels(cam, points, dist.shape)
        near = np.ones(len(points), bool)
        if half_size > 0:
            reach = half_size * cam.K[0, 0] / depth[inside]
        else:
            reach = 0.0
        near[inside] = dist[uv[inside, 1], uv[inside, 0]] <= reach
        seen += inside
        ok &= near
    return ok & (seen >= min_views)


def carve(cameras: Sequence[Camera], masks: Sequence[np.ndarray], lo: np.ndarray, hi: np.ndarray,
          voxel: float, levels: int | None = None, min_views: int = 2, coarse_cells: int = 64) -> np.ndarray:
    """(K, 3) centres of the voxels (edge ``voxel`` m at the finest level) in the box lo..hi whose
    projection is foreground in every camera that sees them; coarse to fine, each level halving the edge.

    By default the coarsest level has about ``coarse_cells`` voxels along the box's longest side (a large
    room does not make the first grid huge). A coarse voxel is kept when foreground lies within its projected
    size in every view that sees it (so thin parts survive); the finest level tests the centre's own pixel.
    """
    if levels is None:
        levels = max(2, 1 + int(np.ceil(np.log2(max(1.0, float(np.max(hi - lo)) / (coarse_cells * voxel))))))
    size = voxel * 2 ** (levels - 1)
    axes = [np.arange(a + size / 2, b, size) for a, b in zip(lo, hi)]
    points = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    distances = [cv2.distanceTransform((~np.asarray(m, bool)).astype(np.uint8), cv2.DIST_L2, 3) for m in masks]
    for level in range(levels):
        half = 0.5 * np.sqrt(3.0) * size if level < levels - 1 else 0.0
        points = points[_views_agree(cameras, distances, points, half, min_views)]
        if level == levels - 1 or len(points) == 0:
            break
        size /= 2
        offsets = np.stack(np.meshgrid(*[[-size / 2, size / 2]] * 3, indexing="ij"), axis=-1).reshape(-1, 3)
        points = (points[:, None, :] + offsets[None]).reshape(-1, 3)
    return points


def _pixels(cam: Camera, points: np.ndarray, shape: tuple[int, int]
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """((K, 2) int pixel (u, v) of each point, (K,) bool: in front of the camera and inside the image,
    (K,) depth along the optical axis, metres)."""
    h, w = shape
    uv = np.full((len(points), 2), -1, np.int64)
    depth = cam.world_to_camera(points)[:, 2]
    front = depth > 1e-6
    if np.any(front):
        p = cam.project(points[front])
        ok = np.all(np.isfinite(p), axis=1)
        q = np.full((len(p), 2), -1, np.int64)
        q[ok] = np.rint(np.clip(p[ok], -1e9, 1e9)).astype(np.int64)
        uv[front] = q
    inside = (uv[:, 0] >= 0) & (uv[:, 0] < w) & (uv[:, 1] >= 0) & (uv[:, 1] < h)
    return uv, inside, depth


def _footprint_px(cam: Camera, depth: np.ndarray, size: float) -> int:
    """The half-diagonal in pixels of a voxel of edge ``size`` at the median of the (K,) depths in front."""
    front = depth[depth > 0]
    typical = float(np.median(front)) if front.size else 1.0
    return int(np.ceil(0.5 * size * np.sqrt(3) * cam.K[0, 0] / max(typical, 1e-3)))


def _disk(radius: int) -> np.ndarray:
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))


def hull_masks(cameras: Sequence[Camera], masks: Sequence[np.ndarray | None], voxel: float = 0.03,
               volume: tuple[np.ndarray, np.ndarray] | None = None) -> list[np.ndarray | None]:
    """Each camera's mask cut to the projection of the views' common visual hull (dilated by a voxel's
    footprint). Masks stay as they are when fewer than three cameras have one or the hull is empty."""
    have = [i for i, m in enumerate(masks) if m is not None and m.any()]
    if len(have) < 3:
        return list(masks)
    cams = [cameras[i] for i in have]
    try:
        lo, hi = volume if volume is not None else capture_volume(cams)
    except np.linalg.LinAlgError:  # optical axes all parallel: no common volume to carve
        return list(masks)
    # seen by all but one: two opposite cameras alone agree on their whole common axis
    points = carve(cams, [masks[i] for i in have], lo, hi, voxel, min_views=len(cams) - 1)
    if len(points) == 0:
        return list(masks)
    out = list(masks)
    for i, cam in zip(have, cams):
        uv, inside, depth = _pixels(cam, points, masks[i].shape)
        hull = np.zeros(masks[i].shape, np.uint8)
        hull[uv[inside, 1], uv[inside, 0]] = 1
        r = _footprint_px(cam, depth, voxel)
        hull = cv2.dilate(hull, _disk(max(1, r)))
        out[i] = masks[i] & hull.astype(bool)
    return out
