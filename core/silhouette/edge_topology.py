"""Edge adjacency of a triangle mesh, built once per topology and reused for every pose and camera."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class EdgeTopology:
    """Unique undirected edges of a triangle mesh and the (up to two) faces sharing each.

    Attributes:
        faces: (M, 3) int vertex indices of the triangles.
        edges: (E, 2) int vertex indices, smaller index first.
        edge_faces: (E, 2) int faces on either side; the second is −1 on a boundary edge. On a
            non-manifold edge (more than two faces) the first two faces in face order are kept.
        n_vertices: number of mesh vertices N.
        n_nonmanifold: number of edges shared by more than two faces.
    """

    faces: np.ndarray
    edges: np.ndarray
    edge_faces: np.ndarray
    n_vertices: int
    n_nonmanifold: int

    @property
    def boundary(self) -> np.ndarray:
        """(E,) bool edges with a single face (open mesh border, e.g. a skirt hem)."""
        return self.edge_faces[:, 1] < 0


def validate_faces(faces: np.ndarray, n_vertices: int, what: str = "mesh") -> np.ndarray:
    """(M, 3) int copy of ``faces``; raises naming ``what`` when the shape or an index is wrong."""
    f = np.asarray(faces)
    if f.ndim != 2 or f.shape[1] != 3 or f.shape[0] == 0:
        raise ValueError(f"{what}: faces must be a non-empty (M, 3) triangle array, got shape {f.shape}")
    if not np.issubdtype(f.dtype, np.integer):
        raise ValueError(f"{what}: faces must be integer vertex indices, got {f.dtype}")
    if f.min() < 0 or f.max() >= n_vertices:
        raise ValueError(f"{what}: face vertex index out of range [0, {n_vertices}) "
                         f"(min {int(f.min())}, max {int(f.max())})")
    return f.astype(np.int64)


def build_edge_topology(faces: np.ndarray, n_vertices: int, what: str = "mesh") -> EdgeTopology:
    """Edge list and edge -> face adjacency of (M, 3) triangles over ``n_vertices`` vertices."""
    f = validate_faces(faces, n_vertices, what)
    m = f.shape[0]
    half = np.stack([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]], axis=1).reshape(-1, 2)
    half.sort(axis=1)
    face_of = np.repeat(np.arange(m), 3)
    key = half[:, 0] * n_vertices + half[:, 1]
    uniq, first, inverse, counts = np.unique(key, return_index=True, return_inverse=True, return_counts=True)
    order = np.argsort(inverse, kind="stable")
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    f0 = face_of[order[starts]]
    f1 = np.where(counts >= 2, face_of[order[np.minimum(starts + 1, order.size - 1)]], -1)
    return EdgeTopology(f, half[first], np.stack([f0, f1], axis=1), int(n_vertices),
                        int(np.count_nonzero(counts > 2)))
