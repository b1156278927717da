"""Fast overlay: posed meshes projected with lens distortion, filled, tinted and outlined over one view.

Each mesh's mask is the exact pixel-centre fill of its projected triangles (``core.silhouette``): a pixel
belongs to the mesh when its centre lies inside the union of the mesh's distorted triangles. Where meshes
overlap, the front one is found by painting every triangle of every mesh far-to-near (by mean depth) into
a label image; the tint is then a flat alpha blend per mesh and the outline of each mesh's visible region
is drawn opaque in its colour.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ..camera import Camera
from ..silhouette.rasterize import faces_in_front, fill_triangles, project_vertices
from .overlay_mesh import OverlayMesh
from .refine import refine_for_distortion

_SHIFT = 4
_LIMIT = 1 << 20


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
class _Projected:
    uv: np.ndarray        # (N, 2) distorted pixels
    triangles: np.ndarray  # (M, 3) triangles in front of the camera
    depth: np.ndarray     # (M,) mean depth of each, metres


def _project(mesh: OverlayMesh, camera: Camera, near: float, max_edge_px: float) -> _Projected:
    v, tri = refine_for_distortion(mesh.vertices, mesh.triangles, camera, max_edge_px=max_edge_px, near=near)
    uv, depth = project_vertices(v, camera)
    tri = tri[faces_in_front(tri, depth, near)]
    return _Projected(uv, tri, depth[tri].mean(axis=1) if len(tri) else np.zeros(0))


def paint_front_labels(projected: list[_Projected], size: tuple[int, int]) -> np.ndarray:
    """(H, W) uint8 label of the nearest mesh (i + 1) per pixel, painting all triangles far to near."""
    w, h = size
    labels = np.zeros((h, w), np.uint8)
    if len(projected) > 255:
        raise ValueError(f"at most 255 meshes per overlay, got {len(projected)}")
    tris = [p.uv[p.triangles] for p in projected]
    if not sum(len(t) for t in tris):
        return labels
    tri = np.concatenate(tris)
    depth = np.concatenate([p.depth for p in projected])
    label = np.concatenate([np.full(len(t), i + 1, np.uint8) for i, t in enumerate(tris)])
    lo, hi = tri.min(axis=1), tri.max(axis=1)
    on = (hi[:, 0] >= -0.5) & (lo[:, 0] <= w - 0.5) & (hi[:, 1] >= -0.5) & (lo[:, 1] <= h - 0.5)
    order = np.nonzero(on)[0][np.argsort(-depth[on], kind="stable")]
    pts = np.round(np.clip(tri[order], -_LIMIT, _LIMIT) * (1 << _SHIFT)).astype(np.int32)
    for p, lab in zip(pts, label[order]):
        cv2.fillConvexPoly(labels, p, int(lab), cv2.LINE_8, _SHIFT)
    return labels


def resolve_labels(painted: np.ndarray, masks: list[np.ndarray]) -> np.ndarray:
    """Front labels restricted to the exact masks: a pixel keeps its painted label only if that mesh's mask
    covers it (cv2's fill reaches half a pixel further), otherwise it takes the first mesh covering it."""
    if not masks:
        return np.zeros_like(painted)
    stack = np.stack(masks)                                     # (n, H, W)
    union = stack.any(axis=0)
    idx = np.clip(painted.astype(np.int64) - 1, 0, len(masks) - 1)
    ok = (painted > 0) & np.take_along_axis(stack, idx[None], axis=0)[0]
    fallback = (np.argmax(stack, axis=0) + 1).astype(np.uint8)
    return np.where(ok, painted, np.where(union, fallback, 0)).astype(np.uint8)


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
    projected = [_project(m, camera, near, max_edge_px) for m in meshes]
    masks = [fill_triangles(p.uv, p.triangles, camera.size) for p in projected]
    labels = resolve_labels(paint_front_labels(projected, camera.size), masks)
    mask = labels > 0
    return ViewOverlay(image=tint(img, labels, meshes, outline), mask=mask, labels=labels)
