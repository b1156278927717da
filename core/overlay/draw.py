"""Fast overlay: posed meshes projected with lens distortion, filled, tinted and outlined over one view.

A z-buffer over the projected triangles of all meshes (numpy, per pixel centre): a pixel shows mesh i when
its centre lies inside (or on the edge of) one of mesh i's distorted triangles and that triangle is the
nearest there; the model's mask is every pixel that shows a mesh. The tint is a flat alpha blend per mesh
and the outline of each mesh's visible region is drawn opaque in its colour.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ..camera import Camera
from ..silhouette.rasterize import faces_in_front, project_vertices
from .overlay_mesh import OverlayMesh
from .refine import refine_for_distortion

@dataclass
class ViewOverlay:
    """One camera's overlay.

    Attributes:
        image: (H, W, 3) uint8 RGB footage with the meshes drawn over it.
        mask: (H, W) bool pixels covered by any mesh (the model's silhouette).
        labels: (H, W) uint8, 0 where no mesh, i + 1 where mesh i is in front.
    """

    image: np.ndarray
    mask: np.ndarray
    labels: np.ndarray


def check_image(image: np.ndarray, camera: Camera, what: str = "footage") -> np.ndarray:
    """``image`` as (H, W, 3) uint8 of ``camera.size``; ValueError naming the camera otherwise."""
    img = np.asarray(image)
    w, h = camera.size
    if img.shape != (h, w, 3) or img.dtype != np.uint8:
        raise ValueError(f"camera '{camera.name}': {what} must be ({h}, {w}, 3) uint8 RGB, "
                         f"got {img.shape} {img.dtype}")
    return img


@dataclass
class ProjectedMesh:
    """A mesh seen by one camera.

    Attributes:
        uv: (N, 2) distorted pixels of the (refined) vertices.
        depth: (N,) their depths along the optical axis, metres.
        triangles: (M, 3) the triangles in front of the camera.
    """

    uv: np.ndarray
    depth: np.ndarray
    triangles: np.ndarray


def project_mesh(mesh: OverlayMesh, camera: Camera, near: float = 0.01, max_edge_px: float = 16.0) -> ProjectedMesh:
    """Refine ``mesh`` for the lens (``refine_for_distortion``), project it, drop triangles at depth <= near."""
    v, tri = refine_for_distortion(mesh.vertices, mesh.triangles, camera, max_edge_px=max_edge_px, near=near)
    uv, depth = project_vertices(v, camera)
    return ProjectedMesh(uv, depth, tri[faces_in_front(tri, depth, near)])


def _candidates(tri: np.ndarray, size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pixel centres in the bounding boxes of (M, 3, 2) triangles: (K,) triangle index, (K,) u, (K,) v."""
    w, h = size
    lo = np.maximum(np.ceil(tri.min(axis=1)), 0).astype(np.int64)
    hi = np.minimum(np.floor(tri.max(axis=1)), [w - 1, h - 1]).astype(np.int64)
    nx, ny = hi[:, 0] - lo[:, 0] + 1, hi[:, 1] - lo[:, 1] + 1
    count = np.where((nx > 0) & (ny > 0), nx * ny, 0)
    idx = np.repeat(np.arange(len(tri)), count)
    offset = np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
    return idx, lo[idx, 0] + offset % nx[idx], lo[idx, 1] + offset // nx[idx]


def front_labels(projected: list[ProjectedMesh], size: tuple[int, int], chunk: int = 1 << 21) -> np.ndarray:
    """(H, W) uint8 label (i + 1) of the mesh nearest to the camera at each pixel centre, 0 where none.

    A z-buffer over every triangle of every mesh: pixel centres inside a projected triangle (edges
    included) take its depth interpolated as 1 / z (linear in the image for a pinhole), the nearest wins.
    Triangles are processed in chunks of at most ``chunk`` candidate pixels.
    """
    w, h = size
    if len(projected) > 255:
        raise ValueError(f"at most 255 meshes per overlay, got {len(projected)}")
    labels = np.zeros(h * w, np.uint8)
    nearest = np.zeros(h * w)                                     # 1 / depth of the nearest hit, 0 = none
    tri = np.concatenate([p.uv[p.triangles] for p in projected] + [np.zeros((0, 3, 2))])
    inv = np.concatenate([1.0 / p.depth[p.triangles] for p in projected] + [np.zeros((0, 3))])
    lab = np.concatenate([np.full(len(p.triangles), i + 1, np.uint8) for i, p in enumerate(projected)]
                         + [np.zeros(0, np.uint8)])
    with np.errstate(invalid="ignore"):
        keep = np.isfinite(tri).all(axis=(1, 2))
    tri, inv, lab = tri[keep], inv[keep], lab[keep]
    area = ((tri[:, 1, 0] - tri[:, 0, 0]) * (tri[:, 2, 1] - tri[:, 0, 1])
            - (tri[:, 2, 0] - tri[:, 0, 0]) * (tri[:, 1, 1] - tri[:, 0, 1]))
    nonzero = np.abs(area) > 1e-12
    tri, inv, lab, area = tri[nonzero], inv[nonzero], lab[nonzero], area[nonzero]
    boxes = np.prod(np.maximum(np.floor(tri.max(axis=1)) - np.ceil(tri.min(axis=1)) + 1, 0), axis=1)
    total = np.cumsum(boxes)
    start = 0
    while start < len(tri):
        done = total[start - 1] if start else 0.0
        stop = max(start + 1, int(np.searchsorted(total, done + chunk, side="right")))
        t = slice(start, stop)
        start = stop
        tt = tri[t]
        k, u, v = _candidates(tt, size)
        if not len(k):
            continue
        corners = tt[k]                                           # (K, 3, 2)
        du, dv = corners[:, :, 0] - u[:, None], corners[:, :, 1] - v[:, None]
        # signed areas (corner j+1, corner j+2, pixel) / triangle area = barycentric weight of corner j
        bary = (du[:, [1, 2, 0]] * dv[:, [2, 0, 1]] - du[:, [2, 0, 1]] * dv[:, [1, 2, 0]]) / area[t][k, None]
        inside = np.all(bary >= -1e-12, axis=1)
        k, pix = k[inside], (v * w + u)[inside]
        iz = np.einsum("ij,ij->i", bary[inside], inv[t][k])
        best = nearest.copy()
        np.maximum.at(best, pix, iz)
        win = (iz == best[pix]) & (iz > nearest[pix])
        nearest = best
        labels[pix[win]] = lab[t][k[win]]
    return labels.reshape(h, w)


def tint(image: np.ndarray, labels: np.ndarray, meshes: list[OverlayMesh], outline: bool = True) -> np.ndarray:
    """(H, W, 3) uint8: each mesh's visible pixels blended with its colour at its alpha, plus its outline."""
    out = image.astype(np.float32)
    for i, mesh in enumerate(meshes):
        sel = labels == i + 1
        if sel.any():
            out[sel] = (1.0 - mesh.alpha) * out[sel] + mesh.alpha * np.asarray(mesh.colour, np.float32)
    out = np.clip(np.round(out), 0, 255).astype(np.uint8)
    if outline:
        for i, mesh in enumerate(meshes):
            contours, _ = cv2.findContours((labels == i + 1).astype(np.uint8), cv2.RETR_LIST,
                                           cv2.CHAIN_APPROX_NONE)
            cv2.drawContours(out, contours, -1, tuple(int(c) for c in mesh.colour), 1, cv2.LINE_8)
    return out


def draw_overlay(image: np.ndarray, camera: Camera, meshes: list[OverlayMesh], outline: bool = True,
                 near: float = 0.01, max_edge_px: float = 16.0) -> ViewOverlay:
    """Draw posed ``meshes`` over ``image`` (H, W, 3) uint8 RGB, the footage of ``camera``.

    Vertices are projected with the camera's distortion (``Camera.project``); with distortion, edges longer
    than ``max_edge_px`` projected pixels are subdivided first so filled edges bend with the lens. Triangles
    with a vertex at depth <= ``near`` metres are dropped.
    """
    img = check_image(image, camera)
    labels = front_labels([project_mesh(m, camera, near, max_edge_px) for m in meshes], camera.size)
    mask = labels > 0
    return ViewOverlay(image=tint(img, labels, meshes, outline), mask=mask, labels=labels)
