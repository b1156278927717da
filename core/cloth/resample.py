"""Resample an arbitrary tube-shaped skirt mesh into a rings x columns particle grid.

The tube's axis is the direction its surface normals avoid: the eigenvector of the smallest
eigenvalue of the area-weighted normal scatter ``sum a n n^T`` (a PCA of the normals; a PCA of the
vertices is ambiguous for a skirt about as wide as it is long).  It is oriented towards the
pelvis' up, so the top end is the waistband, and passes through the area-weighted centroid.
Each column ``j`` is the intersection of the mesh with the half-plane through the axis at the
column's angle (see :mod:`.frame`: column 0 in front); the crossing points of the mesh edges
with that half-plane, ordered by height, form the column's profile, which is resampled at
``rings`` points equally spaced along its arc length (ring 0 at the top rim, the last ring at
the bottom rim).
"""

from __future__ import annotations

import numpy as np

from .frame import FORWARD_LOCAL, UP_LOCAL, check_transform, invert_transform, transform_points
from .grid import SkirtGrid
from ..mesh import check_mesh


def tube_axis(V: np.ndarray, F: np.ndarray, up: np.ndarray = UP_LOCAL, name: str = "skirt mesh"
              ) -> tuple[np.ndarray, np.ndarray]:
    """(3,) point on and (3,) unit direction (towards ``up``) of a tube mesh's axis."""
    A, B, C = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    cross = np.cross(B - A, C - A)
    area = 0.5 * np.linalg.norm(cross, axis=1)
    if area.sum() <= 0:
        raise ValueError(f"{name}: the mesh has no area")
    n = cross / np.maximum(2 * area, 1e-300)[:, None]
    M = (n * area[:, None]).T @ n
    w, U = np.linalg.eigh(M)
    if w[0] > 0.5 * w[1] or w[1] < 0.25 * w[2]:
        raise ValueError(f"{name}: not tube-shaped (normal scatter eigenvalues {np.round(w, 4)}: "
                         "a tube has one small and two similar large ones)")
    axis = U[:, 0]
    if abs(axis @ up) < 0.3:
        raise ValueError(f"{name}: the tube's axis {np.round(axis, 3)} is not roughly vertical in the "
                         "pelvis frame, so its waistband end is ambiguous")
    axis = axis if axis @ up > 0 else -axis
    centre = (area[:, None] * (A + B + C) / 3).sum(0) / area.sum()
    return centre, axis


def skirt_from_mesh(V: np.ndarray, F: np.ndarray, rings: int = 20, columns: int = 48,
                    pelvis_world: np.ndarray | None = None, name: str = "skirt mesh") -> SkirtGrid:
    """Resample a tube mesh (V (N, 3) metres, F (M, 3)) into a skirt grid in the pelvis frame.

    Args:
        pelvis_world: (4, 4) pelvis world transform of the pose the mesh is given in; None if V
            is already in the pelvis frame.
    """
    V, F = check_mesh(V, F, name)
    if rings < 2 or columns < 3:
        raise ValueError(f"{name}: need rings >= 2 and columns >= 3, got {rings} x {columns}")
    if pelvis_world is not None:
        T = check_transform(pelvis_world, f"{name}: pelvis_world")
        V = transform_points(invert_transform(T), V)
    c, axis = tube_axis(V, F, name=name)
    e1 = FORWARD_LOCAL - (FORWARD_LOCAL @ axis) * axis
    if np.linalg.norm(e1) < 1e-6:
        raise ValueError(f"{name}: the tube's axis is parallel to the pelvis' forward axis")
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    psi = 2 * np.pi * np.arange(columns) / columns
    dirs = np.cos(psi)[:, None] * e1 + np.sin(psi)[:, None] * e2  # (C, 3)
    normals = -np.sin(psi)[:, None] * e1 + np.cos(psi)[:, None] * e2
    E = np.unique(np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1), axis=0)
    s = (V - c) @ normals.T  # (N, C) signed distance to each column's plane
    sa, sb = s[E[:, 0]], s[E[:, 1]]  # (E, C)
    cross = (sa >= 0) != (sb >= 0)
    e_idx, col = np.nonzero(cross)
    t = sa[e_idx, col] / (sa[e_idx, col] - sb[e_idx, col])
    X = V[E[e_idx, 0]] + t[:, None] * (V[E[e_idx, 1]] - V[E[e_idx, 0]]) - c
    r = np.einsum("ij,ij->i", X, dirs[col])
    keep = r > 0
    col, h, r = col[keep], X[keep] @ axis, r[keep]
    counts = np.bincount(col, minlength=columns)
    if np.any(counts < 2):
        raise ValueError(f"{name}: column {int(np.argmin(counts))} crosses the mesh fewer than twice; "
                         "the mesh does not surround its axis")
    order = np.lexsort((-h, col))
    col, h, r = col[order], h[order], r[order]
    start = np.concatenate([[0], np.cumsum(counts)[:-1]])
    step = np.hypot(np.diff(h), np.diff(r))
    step[np.diff(col) != 0] = 0.0
    arc = np.concatenate([[0.0], np.cumsum(step)])
    arc -= arc[start][col]
    total = arc[start + counts - 1]
    if np.any(total <= 0):
        raise ValueError(f"{name}: column {int(np.argmin(total))} has a zero-length profile")
    u = arc / total[col]  # 0..1 within each column
    keyed = 2.0 * col + u
    targets = 2.0 * np.arange(columns)[None, :] + np.linspace(0, 1, rings)[:, None]  # (R, C)
    hi = np.searchsorted(keyed, targets.reshape(-1), side="left")
    hi = np.clip(hi, np.repeat(start[None], rings, 0).reshape(-1) + 1,
                 np.repeat((start + counts - 1)[None], rings, 0).reshape(-1))
    lo = hi - 1
    du = keyed[hi] - keyed[lo]
    wgt = np.where(du > 0, (targets.reshape(-1) - keyed[lo]) / np.where(du > 0, du, 1.0), 0.0)
    hh = h[lo] + wgt * (h[hi] - h[lo])
    rr = r[lo] + wgt * (r[hi] - r[lo])
    cc = np.tile(np.arange(columns), rings)
    local = c + hh[:, None] * axis + rr[:, None] * dirs[cc]
    return SkirtGrid.from_local(local.reshape(rings, columns, 3), name)
