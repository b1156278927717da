"""Edge refinement so that straight-edged triangle fills follow the lens distortion's curvature.

A triangle is filled with straight edges between its projected (distorted) vertices, but distortion bends
straight 3D edges. Every edge whose projection is longer than ``max_edge_px`` is split at its 3D midpoint
(red-green refinement: the decision is per edge, so neighbouring triangles agree and no cracks open), and
this is repeated until no projected edge is longer or ``max_levels`` is reached.
"""

from __future__ import annotations

import numpy as np

from ..camera import Camera
from ..silhouette.rasterize import project_vertices

# Per number of split edges: sub-triangles over the local indices a, b, c = 0, 1, 2 and the midpoints
# m0 (edge ab), m1 (bc), m2 (ca) = 3, 4, 5, with the triangle rotated so that the split edges come first.
_SPLITS = {
    1: ((0, 3, 2), (3, 1, 2)),
    2: ((3, 1, 4), (0, 3, 4), (0, 4, 2)),
    3: ((0, 3, 5), (3, 1, 4), (5, 4, 2), (3, 4, 5)),
}


def split_long_edges(vertices: np.ndarray, triangles: np.ndarray, long_edge: np.ndarray,
                     edges: np.ndarray, edge_of: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One refinement level.

    Args:
        vertices: (V, 3) metres. triangles: (T, 3) int.
        long_edge: (E,) bool, edges to split. edges: (E, 2) int unique edges. edge_of: (T, 3) int index
            into ``edges`` of each triangle's edges ab, bc, ca.
    Returns:
        (V + S, 3) vertices (the S midpoints appended) and the refined (T', 3) triangles, same winding.
    """
    mid_index = np.full(len(edges), -1, dtype=np.int64)
    mid_index[long_edge] = len(vertices) + np.arange(int(long_edge.sum()))
    mids = 0.5 * (vertices[edges[long_edge, 0]] + vertices[edges[long_edge, 1]])
    m = mid_index[edge_of]                                   # (T, 3) midpoint of ab, bc, ca or -1
    split = m >= 0
    count = split.sum(axis=1)
    out = [triangles[count == 0]]
    for n, pattern in _SPLITS.items():
        sel = np.nonzero(count == n)[0]
        if not len(sel):
            continue
        s = split[sel]
        if n == 1:
            first = np.argmax(s, axis=1)                      # the split edge becomes ab
        elif n == 2:
            first = (np.argmin(s, axis=1) + 1) % 3            # the unsplit edge becomes ca
        else:
            first = np.zeros(len(sel), dtype=np.int64)
        rot = (first[:, None] + np.arange(3)[None, :]) % 3
        local = np.concatenate([np.take_along_axis(triangles[sel], rot, axis=1),
                                np.take_along_axis(m[sel], rot, axis=1)], axis=1)   # (n_sel, 6)
        out.extend(local[:, list(p)] for p in pattern)
    return np.concatenate([vertices, mids]), np.concatenate(out).astype(np.int64)


def unique_edges(triangles: np.ndarray, n_vertices: int) -> tuple[np.ndarray, np.ndarray]:
    """(E, 2) unique undirected edges and (T, 3) the index of each triangle's edges ab, bc, ca."""
    half = np.stack([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]], axis=1).reshape(-1, 2)
    half = np.sort(half, axis=1)
    key = half[:, 0] * n_vertices + half[:, 1]
    _, first, inverse = np.unique(key, return_index=True, return_inverse=True)
    return half[first], inverse.reshape(-1, 3)


def refine_for_distortion(vertices: np.ndarray, triangles: np.ndarray, camera: Camera, max_edge_px: float = 16.0,
                          max_levels: int = 5, near: float = 0.01) -> tuple[np.ndarray, np.ndarray]:
    """(V', 3) vertices and (T', 3) triangles whose projected edges are at most ``max_edge_px`` long.

    Only for cameras with distortion (a pinhole maps straight edges to straight edges: returned as is).
    Edges with an end at depth <= ``near`` metres are not split (those triangles are not drawn).
    """
    v = np.asarray(vertices, dtype=np.float64)
    tri = np.asarray(triangles, dtype=np.int64)
    if not camera.has_distortion or not len(tri):
        return v, tri
    for _ in range(max_levels):
        edges, edge_of = unique_edges(tri, len(v))
        uv, depth = project_vertices(v, camera)
        length = np.linalg.norm(uv[edges[:, 0]] - uv[edges[:, 1]], axis=1)
        front = (depth[edges[:, 0]] > near) & (depth[edges[:, 1]] > near)
        long_edge = front & np.isfinite(length) & (length > max_edge_px)
        if not long_edge.any():
            break
        v, tri = split_long_edges(v, tri, long_edge, edges, edge_of)
    return v, tri
