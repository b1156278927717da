"""Rim-to-contour correspondences for the silhouette ICP (paper §2.3–2.4), both directions.

model -> image: each projected rim point is paired with the nearest point of the segmented contour
(k = 2 nearest contour samples and the foot of the perpendicular on the segment between them when they
are neighbours, < 1.5 px apart: sub-pixel along the contour as well as across it).
image -> model (symmetric, optional): each contour point is paired with the nearest projected rim
point, so contour the model does not cover still pulls the model outwards and the model cannot shrink
inside the silhouette. With contour normals the target is the foot of the rim point on the contour's
tangent line through the contour point (point-to-line, so sparse rim points are not dragged along the
contour) and the residual is the normal offset; without, the target is the contour point itself.

Both give pairs (model vertex id, target pixel); the pose solver turns the target pixels into Plücker
lines (``Camera.pixel_plucker``) and asks the vertex to lie on them. Weights: robust scale
s = 1.4826 · median(model -> image distances) (at least ``scale_floor``), cutoff
c = clip(tuning · s, min_cutoff, max_distance), Tukey biweight (default) or Huber, zero at and beyond c;
image -> model weights use the same c times ``symmetric_weight`` on their residual, and are zero when
the contour point is farther than c from its rim point; with ``balance_directions`` they are also
scaled by K_rim / P_contour so both directions carry the same total weight (a contour has several
times more points than a rim).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from .robust_weights import ROBUST_KINDS, robust_scale, robust_weights


@dataclass(frozen=True)
class MatchParams:
    """Correspondence settings.

    Attributes:
        robust: "tukey" (default) or "huber".
        tuning: cutoff in robust scales (4.685, Tukey's 95 % efficiency constant).
        scale_floor: px, minimum robust scale (1.0).
        min_cutoff: px, the cutoff never drops below this (15), so a tracking step of a few pixels
            or an uncovered limb is not rejected when most of the outline already fits.
        max_distance: px, hard gate (50): farther pairs get weight 0.
        symmetric: also build image -> model pairs (True).
        symmetric_weight: factor on image -> model weights (1.0).
        balance_directions: scale image -> model weights by (number of rim points) / (number of
            contour points) (True).
    """

    robust: str = "tukey"
    tuning: float = 4.685
    scale_floor: float = 1.0
    min_cutoff: float = 15.0
    max_distance: float = 50.0
    symmetric: bool = True
    symmetric_weight: float = 1.0
    balance_directions: bool = True

    def __post_init__(self) -> None:
        if self.robust not in ROBUST_KINDS:
            raise ValueError(f"MatchParams.robust: {self.robust!r} not in {ROBUST_KINDS}")
        for name in ("tuning", "scale_floor", "min_cutoff", "max_distance"):
            if not getattr(self, name) > 0:
                raise ValueError(f"MatchParams.{name} must be > 0, got {getattr(self, name)}")
        if self.symmetric_weight < 0:
            raise ValueError(f"MatchParams.symmetric_weight must be >= 0, got {self.symmetric_weight}")


@dataclass
class Correspondences:
    """K model-point / target-pixel pairs.

    Attributes:
        vertex_ids: (K,) int model vertex indices.
        model_uv: (K, 2) projected model points (px).
        target_uv: (K, 2) target contour pixels (distorted image coordinates).
        distance: (K,) |target − model| in px (the residual the weight was computed from).
        weights: (K,) robust weights in [0, 1] (times symmetric_weight for image -> model pairs).
        camera: (K,) int camera index.
        direction: (K,) int8, 0 = model -> image, 1 = image -> model.
    """

    vertex_ids: np.ndarray
    model_uv: np.ndarray
    target_uv: np.ndarray
    distance: np.ndarray
    weights: np.ndarray
    camera: np.ndarray
    direction: np.ndarray

    def __len__(self) -> int:
        return int(self.vertex_ids.size)

    def subset(self, keep: np.ndarray) -> "Correspondences":
        """The pairs selected by a (K,) bool or index array."""
        return Correspondences(*(getattr(self, f)[keep] for f in _FIELDS))

    def active(self) -> "Correspondences":
        """The pairs with a positive weight."""
        return self.subset(self.weights > 0)

    @staticmethod
    def concatenate(parts: list["Correspondences"]) -> "Correspondences":
        """All pairs of several views / directions, in order."""
        if not parts:
            return empty_correspondences()
        return Correspondences(*(np.concatenate([getattr(p, f) for p in parts]) for f in _FIELDS))


_FIELDS = ("vertex_ids", "model_uv", "target_uv", "distance", "weights", "camera", "direction")


def empty_correspondences() -> Correspondences:
    """A set of zero pairs."""
    z = np.zeros(0)
    return Correspondences(np.zeros(0, np.int64), np.zeros((0, 2)), np.zeros((0, 2)), z, z.copy(),
                           np.zeros(0, np.int64), np.zeros(0, np.int8))


def nearest_on_contour(points: np.ndarray, contour: np.ndarray, tree: cKDTree | None = None) -> np.ndarray:
    """(K, 2) nearest points of the contour polyline samples (P, 2) to (K, 2) query points.

    Uses the two nearest samples and projects onto the segment between them when they are adjacent
    (< 1.5 px apart), else the nearest sample.
    """
    points = np.asarray(points, float).reshape(-1, 2)
    if tree is None:
        tree = cKDTree(contour)
    k = 2 if len(contour) >= 2 else 1
    _, idx = tree.query(points, k=k)
    if k == 1:
        return contour[idx].copy()
    a, b = contour[idx[:, 0]], contour[idx[:, 1]]
    ab = b - a
    L2 = np.einsum("ij,ij->i", ab, ab)
    t = np.clip(np.einsum("ij,ij->i", points - a, ab) / np.maximum(L2, 1e-12), 0.0, 1.0)
    foot = a + t[:, None] * ab
    return np.where((L2 < 1.5 ** 2)[:, None], foot, a)


def match_rim_to_contour(vertex_ids: np.ndarray, rim_uv: np.ndarray, contour: np.ndarray,
                         camera_index: int = 0, params: MatchParams | None = None,
                         contour_normals: np.ndarray | None = None) -> Correspondences:
    """Correspondences of one view between rim points and the segmented contour.

    Args:
        vertex_ids: (K,) int rim vertex indices.
        rim_uv: (K, 2) their projections (px).
        contour: (P, 2) segmented contour points (px), e.g. ``level_set_contour(result.phi)``.
        camera_index: stored in every pair.
        params: ``MatchParams()`` by default.
        contour_normals: optional (P, 2) unit normals of the contour points
            (``level_set_contour_normals``) for point-to-line image -> model pairs.
    Returns:
        model -> image pairs first, then (if symmetric) image -> model pairs.
    """
    p = params or MatchParams()
    vertex_ids = np.asarray(vertex_ids, np.int64).reshape(-1)
    rim_uv = np.asarray(rim_uv, float).reshape(-1, 2)
    contour = np.asarray(contour, float).reshape(-1, 2)
    if contour_normals is not None:
        contour_normals = np.asarray(contour_normals, float).reshape(-1, 2)
        if contour_normals.shape != contour.shape:
            raise ValueError(f"match_rim_to_contour (camera {camera_index}): {len(contour_normals)} contour "
                             f"normals for {len(contour)} contour points")
    if vertex_ids.size != rim_uv.shape[0]:
        raise ValueError(f"match_rim_to_contour (camera {camera_index}): {vertex_ids.size} vertex ids for "
                         f"{rim_uv.shape[0]} rim points")
    if not len(rim_uv) or not len(contour):
        return empty_correspondences()
    target = nearest_on_contour(rim_uv, contour)
    d = np.linalg.norm(target - rim_uv, axis=1)
    scale = robust_scale(d, p.scale_floor)
    cutoff = float(np.clip(p.tuning * scale, p.min_cutoff, p.max_distance))
    w = robust_weights(d, p.robust, scale, cutoff)
    cam = np.full(d.size, camera_index, np.int64)
    parts = [Correspondences(vertex_ids, rim_uv, target, d, w, cam, np.zeros(d.size, np.int8))]
    if p.symmetric:
        gap, j = cKDTree(rim_uv).query(contour)
        if contour_normals is None:
            tgt, res = contour.copy(), gap
        else:
            off = np.einsum("ij,ij->i", contour - rim_uv[j], contour_normals)
            tgt, res = rim_uv[j] + off[:, None] * contour_normals, np.abs(off)
        factor = p.symmetric_weight * (min(1.0, len(rim_uv) / len(contour)) if p.balance_directions else 1.0)
        ws = np.where(gap < cutoff, robust_weights(res, p.robust, scale, cutoff), 0.0) * factor
        parts.append(Correspondences(vertex_ids[j], rim_uv[j], tgt, res, ws,
                                     np.full(gap.size, camera_index, np.int64), np.ones(gap.size, np.int8)))
    return Correspondences.concatenate(parts)
