"""Exact point-to-triangle-mesh distances (brute force, for reference and validation)."""

from __future__ import annotations

import numpy as np


def check_mesh(V: np.ndarray, F: np.ndarray, what: str) -> tuple[np.ndarray, np.ndarray]:
    """Validate a triangle mesh: V (N, 3) finite floats, F (M, 3) ints in range; raises ValueError."""
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F)
    if V.ndim != 2 or V.shape[1] != 3 or V.shape[0] < 3:
        raise ValueError(f"{what}: vertices must be (N >= 3, 3), got {V.shape}")
    if not np.all(np.isfinite(V)):
        raise ValueError(f"{what}: vertices contain non-finite values")
    if F.ndim != 2 or F.shape[1] != 3 or F.shape[0] < 1:
        raise ValueError(f"{what}: faces must be (M >= 1, 3) triangles, got {F.shape}")
    if not np.issubdtype(F.dtype, np.integer):
        raise ValueError(f"{what}: faces must be integer vertex indices, got dtype {F.dtype}")
    if F.min() < 0 or F.max() >= V.shape[0]:
        raise ValueError(f"{what}: face index out of range [0, {V.shape[0]})")
    return V, F.astype(np.int64)


def closest_on_triangles(P: np.ndarray, A: np.ndarray, B: np.ndarray, C: np.ndarray) -> np.ndarray:
    """Closest points on triangles (A, B, C) to points P, all broadcastable (..., 3) -> (..., 3).

    Region test of Ericson, "Real-Time Collision Detection", 5.1.5, vectorised.
    """
    ab, ac, ap = B - A, C - A, P - A
    d1, d2 = np.sum(ab * ap, -1), np.sum(ac * ap, -1)
    bp = P - B
    d3, d4 = np.sum(ab * bp, -1), np.sum(ac * bp, -1)
    cp = P - C
    d5, d6 = np.sum(ab * cp, -1), np.sum(ac * cp, -1)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    denom = va + vb + vc
    denom = np.where(np.abs(denom) < 1e-300, 1e-300, denom)
    v = vb / denom
    w = vc / denom
    out = A + ab * v[..., None] + ac * w[..., None]  # interior
    with np.errstate(divide="ignore", invalid="ignore"):
        # edge regions
        t_ab = d1 / (d1 - d3)
        t_ac = d2 / (d2 - d6)
        t_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
    e_ab = (vc <= 0) & (d1 >= 0) & (d3 <= 0)
    e_ac = (vb <= 0) & (d2 >= 0) & (d6 <= 0)
    e_bc = (va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0)
    out = np.where(e_bc[..., None], B + (C - B) * np.nan_to_num(t_bc)[..., None], out)
    out = np.where(e_ac[..., None], A + ac * np.nan_to_num(t_ac)[..., None], out)
    out = np.where(e_ab[..., None], A + ab * np.nan_to_num(t_ab)[..., None], out)
    # vertex regions
    out = np.where(((d6 >= 0) & (d5 <= d6))[..., None], C, out)
    out = np.where(((d3 >= 0) & (d4 <= d3))[..., None], B, out)
    out = np.where(((d1 <= 0) & (d2 <= 0))[..., None], A, out)
    return out


def exact_distance(points: np.ndarray, V: np.ndarray, F: np.ndarray, chunk: int = 200_000) -> np.ndarray:
    """(N,) exact unsigned distances of (N, 3) points to the mesh (V, F), metres; O(N M)."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    V, F = check_mesh(V, F, "exact_distance mesh")
    A, B, C = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    out = np.empty(points.shape[0])
    step = max(1, chunk // F.shape[0])
    for s in range(0, points.shape[0], step):
        P = points[s:s + step, None, :]
        Q = closest_on_triangles(P, A[None], B[None], C[None])
        out[s:s + step] = np.sqrt(np.min(np.sum((P - Q) ** 2, -1), axis=1))
    return out


def orient_outward(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, int]:
    """Consistent, outward winding for every connected part of a triangle mesh.

    Meshes assembled from separately modelled parts often have caps wound against their sides or
    whole parts wound inward; the collision body's inside test needs outward normals.  Within a
    part, winding is made consistent by a breadth-first walk over faces sharing an edge
    (a neighbour traversing the shared edge in the same direction is flipped); a closed part is
    then flipped if its signed volume is negative; an open part keeps the winding of the majority
    of its faces.  Returns (M, 3) triangles and the number of faces flipped.
    """
    from scipy.sparse import coo_matrix  # noqa: PLC0415
    from scipy.sparse.csgraph import breadth_first_order, connected_components  # noqa: PLC0415

    m = F.shape[0]
    D = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])  # (3M, 2) directed edges
    face = np.tile(np.arange(m), 3)
    und = np.sort(D, axis=1)
    key = und[:, 0] * V.shape[0] + und[:, 1]
    order = np.argsort(key, kind="stable")
    k_sorted = key[order]
    pair = np.nonzero(k_sorted[1:] == k_sorted[:-1])[0]  # consecutive entries sharing an edge
    e1, e2 = order[pair], order[pair + 1]
    f1, f2 = face[e1], face[e2]
    same_direction = D[e1, 0] == D[e2, 0]  # both traverse the edge a -> b: inconsistent
    G = coo_matrix((np.ones(len(f1)), (f1, f2)), shape=(m, m)).tocsr()
    n_comp, label = connected_components(G, directed=False)
    bad = {}
    for a_, b_, s_ in zip(f1.tolist(), f2.tolist(), same_direction.tolist()):
        bad[(a_, b_)] = bad[(b_, a_)] = s_
    flip = np.zeros(m, dtype=bool)
    for comp in range(n_comp):
        start = int(np.argmax(label == comp))
        walk, pred = breadth_first_order(G, start, directed=False, return_predecessors=True)
        for f in walk[1:].tolist():
            flip[f] = flip[pred[f]] ^ bad[(f, int(pred[f]))]
    Fc = F.copy()
    Fc[flip] = Fc[flip][:, [0, 2, 1]]
    vol = np.einsum("ij,ij->i", V[Fc[:, 0]], np.cross(V[Fc[:, 1]], V[Fc[:, 2]])) / 6.0
    comp_vol = np.bincount(label, vol, minlength=n_comp)
    _, inv, uses = np.unique(key, return_inverse=True, return_counts=True)
    open_face = np.zeros(m, dtype=bool)
    open_face[face[uses[inv.reshape(-1)] == 1]] = True  # faces with a boundary edge
    open_comp = np.bincount(label, open_face, minlength=n_comp) > 0
    kept = np.bincount(label, ~flip, minlength=n_comp)
    total = np.bincount(label, minlength=n_comp)
    reverse = np.where(open_comp, kept < total / 2, comp_vol < 0)
    flip ^= reverse[label]
    out = F.copy()
    out[flip] = out[flip][:, [0, 2, 1]]
    return out, int(np.count_nonzero(flip))
