"""A segmented view prepared for rim-to-contour matching: signed distance, outward normals, contour points.

The segmentation's mask (core/segmentation) becomes a signed distance field whose zero level lies half-way
between inside and outside pixel centres; its edge points, moved onto that level, are the contour the model's
rim is matched to (core.correspondence.rim_matching, paper §2.3).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np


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
