"""Rim (occluding contour) points of a posed mesh seen from a camera (paper §2.4).

Candidates are the contour-generator edges: edges whose two faces face opposite ways with respect to the
camera centre (one front-, one back-facing), plus open-mesh boundary edges (a skirt hem can be
outline) and edges whose other face was dropped. Faces dropped for lying behind the camera do not count. A candidate's vertices are rim points
when their projection lies within ``tolerance`` px of the rendered mask's contour (boundary pixel
centres), which removes contour generators hidden inside the silhouette (interior folds, a leg behind the
other leg).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from .edge_topology import EdgeTopology


@dataclass
class RimPoints:
    """Rim vertices of one view.

    Attributes:
        vertex_ids: (K,) int mesh vertex indices (sorted, unique).
        uv: (K, 2) their distorted pixel projections.
        points: (K, 3) their world positions in metres.
        contour_distance: (K,) px from each projection to the nearest mask-contour pixel centre.
    """

    vertex_ids: np.ndarray
    uv: np.ndarray
    points: np.ndarray
    contour_distance: np.ndarray

    def __len__(self) -> int:
        return int(self.vertex_ids.size)


def front_facing(vertices: np.ndarray, faces: np.ndarray, center: np.ndarray) -> np.ndarray:
    """(M,) bool: the face normal (counter-clockwise winding, right hand) points towards ``center`` (3,)."""
    # (e1 x e2) . d by components on contiguous coordinate arrays: a fraction of np.cross's time on (M, 3) rows
    x, y, z = (np.ascontiguousarray(c) for c in np.asarray(vertices, dtype=np.float64).T)
    i0, i1, i2 = (np.ascontiguousarray(c) for c in np.asarray(faces).T)
    ax, ay, az = x.take(i0), y.take(i0), z.take(i0)
    e1x, e1y, e1z = x.take(i1) - ax, y.take(i1) - ay, z.take(i1) - az
    e2x, e2y, e2z = x.take(i2) - ax, y.take(i2) - ay, z.take(i2) - az
    dx, dy, dz = center[0] - ax, center[1] - ay, center[2] - az
    return ((e1y * e2z - e1z * e2y) * dx + (e1z * e2x - e1x * e2z) * dy + (e1x * e2y - e1y * e2x) * dz) > 0


def contour_generator_edges(topology: EdgeTopology, front: np.ndarray, kept: np.ndarray) -> np.ndarray:
    """(E,) bool candidate rim edges given (M,) front-facing and (M,) kept (in front of camera) faces."""
    f0, f1 = topology.edge_faces[:, 0], topology.edge_faces[:, 1]
    has1 = f1 >= 0
    f1c = np.where(has1, f1, 0)
    k0, k1 = kept[f0], kept[f1c] & has1
    flip = k0 & k1 & (front[f0] != front[f1c])
    one_side = k0 ^ k1  # open-mesh boundary, or the other face was dropped behind the camera
    return flip | one_side


def select_rim(vertices: np.ndarray, uv: np.ndarray, candidate_edges: np.ndarray, topology: EdgeTopology,
               contours: list[np.ndarray], tolerance: float) -> RimPoints:
    """Keep candidate-edge vertices whose (N, 2) projection is within ``tolerance`` px of a contour."""
    vid = np.unique(topology.edges[candidate_edges])
    if vid.size == 0 or not contours:
        empty = np.zeros(0, np.int64)
        return RimPoints(empty, np.zeros((0, 2)), np.zeros((0, 3)), np.zeros(0))
    tree = cKDTree(np.concatenate(contours))
    d, _ = tree.query(uv[vid], distance_upper_bound=tolerance + 1e-9)
    ok = np.isfinite(d)
    vid = vid[ok]
    return RimPoints(vid, uv[vid], vertices[vid], d[ok])
