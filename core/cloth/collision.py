"""Collision body: a posed mesh wrapped in a distance query structure built once per pose.

Choice: a cKDTree over points sampled on the mesh at ``spacing`` (each vertex, edge and face
interior once; see :class:`SurfaceSampler`), each carrying a unit normal (face normal inside a
face, pseudo-normals on edges and vertices).  The signed distance of a point p whose nearest
sample is s with normal n is

    d = sign((p - s) . n) * max(|(p - s) . n|, |p - s| - spacing / 2)

i.e. the distance to the sample's tangent plane near the surface (second-order accurate: error
about lateral^2 / (2 radius of curvature)) and the distance to the sample minus half the
sampling step farther away (convex edges, open boundaries).  Negative inside; the inside test
uses the nearest sample's normal, so it is valid within about one local thickness of the
surface (deep inside a limb, or inside a part hidden in another part, it can be wrong).

Measured by bench/bench_cloth.py on the 2004-vertex legs body (two capped cylinders r = 8 cm),
points within 5 cm of the surface, against the exact solid: at the default 2 cm spacing
6832 samples, build per pose ~1.1 ms (from a :class:`SurfaceSampler` made once per mesh
topology), query of 1000 points ~0.9 ms, error <= 0.4 mm on the smooth sides, up to 1 cm
(p99 8.5 mm, about 1 in 400 signs wrong) within a few mm of the sharp cap rims.  1 cm spacing:
31584 samples, build ~5 ms, query ~3 ms, rims <= 5 mm.  A posed body is smooth except at such
rims, so 2 cm is the default.  Considered but not built (so not measured): per-bone capsules
(fast, but a poor fit to hips and thighs) and a signed distance grid (fast queries, but by
estimate ~10^5 nodes at 1 cm over the skirt's reach, i.e. a build far over the 20 ms budget
with the same kind of queries).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from scipy.sparse import csr_matrix
from scipy.spatial import cKDTree

from ..mesh import check_mesh, orient_outward
from .fastnp import any_true, einsum, true_indices

# points per k-d tree leaf: a cheaper build and ~30 % faster queries than scipy's 16 for the
# draping queries (a few dozen to a thousand points near the surface), measured on the legs body
_LEAF_SIZE = 32


class Collider(Protocol):
    """What draping needs of a collision body."""

    def signed_distance(self, points: np.ndarray, upper_bound: float | None = None) -> np.ndarray: ...

    def push_out(self, points: np.ndarray, margin: float = 0.0, passes: int = 2,
                 upper_bound: float | None = None) -> np.ndarray: ...

    # optional (used by reconstraining when present): see CollisionBody.push_out_with_distance


def _interior_lattice(level: int) -> np.ndarray:
    """(K, 3) barycentric coordinates (i, j, k) / level, i + j + k = level, all >= 1."""
    pts = [(i, j, level - i - j) for i in range(1, level) for j in range(1, level - i)]
    return np.asarray(pts, dtype=np.float64).reshape(-1, 3) / level


def _face_normals(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit face normals (M, 3) and doubled areas (M,) of triangles F over vertices V."""
    cross = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    area2 = np.linalg.norm(cross, axis=1)
    return cross / np.maximum(area2, 1e-300)[:, None], area2


class SurfaceSampler:
    """Sampling pattern of a mesh topology, reusable for every pose of the same mesh.

    Samples at about ``spacing`` (decided on the rest pose), each mesh feature once: vertices
    carry angle-weighted pseudo-normals, points inside edges the mean of the two face normals,
    points inside faces the face normal (so the sign test is right next to sharp edges,
    Baerentzen & Aanaes 2005).  For a pose, samples = ``Ws @ V`` and normals = ``Wn @ face
    normals`` (sparse matrices), so a new pose costs two sparse products and a tree build.

    Triangles are first given a consistent outward winding (``flipped_faces`` counts the flips).

    Attributes:
        F: (M, 3) non-degenerate triangles, outward; Ws: (S, N) sparse sample weights over vertices;
        Wn: (S, M) sparse normal weights over faces; sample_vertex: (S,) nearest mesh vertex.
    """

    def __init__(self, V_rest: np.ndarray, F: np.ndarray, spacing: float, name: str = "body") -> None:
        V, F = check_mesh(V_rest, F, name)
        if not np.isfinite(spacing) or spacing <= 0:
            raise ValueError(f"{name}: spacing must be positive metres, got {spacing}")
        F, self.flipped_faces = orient_outward(V, F)
        fn, area2 = _face_normals(V, F)
        F = F[area2 > 1e-14]
        if F.shape[0] == 0:
            raise ValueError(f"{name}: all faces are degenerate")
        n, m = V.shape[0], F.shape[0]
        corners = V[F]  # (M, 3, 3)
        e_next = np.roll(corners, -1, axis=1) - corners
        e_prev = np.roll(corners, 1, axis=1) - corners
        cosang = np.sum(e_next * e_prev, -1) / (np.linalg.norm(e_next, axis=-1) * np.linalg.norm(e_prev, axis=-1))
        angle = np.arccos(np.clip(cosang, -1.0, 1.0))  # (M, 3) corner angles
        used = np.unique(F)
        row_of = np.full(n, -1)
        row_of[used] = np.arange(used.size)
        s_rows, s_cols, s_w = [np.arange(used.size)], [used], [np.ones(used.size)]
        n_rows, n_cols, n_w = [row_of[F.reshape(-1)]], [np.repeat(np.arange(m), 3)], [angle.reshape(-1)]
        sv = [used]
        off = used.size
        E = np.sort(np.stack([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]], 1).reshape(-1, 2), axis=1)
        ekey, inv = np.unique(E[:, 0] * n + E[:, 1], return_inverse=True)
        E = np.stack([ekey // n, ekey % n], axis=1)
        elen = np.linalg.norm(V[E[:, 1]] - V[E[:, 0]], axis=1)
        k = np.maximum(np.ceil(elen / spacing).astype(int) - 1, 0)  # interior points per edge
        if k.sum():
            eid = np.repeat(np.arange(E.shape[0]), k)
            t = (np.arange(eid.size) - np.repeat(np.cumsum(k) - k, k) + 1) / (k[eid] + 1)
            rows = off + np.arange(eid.size)
            s_rows += [rows, rows]
            s_cols += [E[eid, 0], E[eid, 1]]
            s_w += [1 - t, t]
            sv.append(np.where(t < 0.5, E[eid, 0], E[eid, 1]))
            # the faces adjacent to each edge: inv maps (face, corner) -> edge
            face_of = np.repeat(np.arange(m), 3)
            order = np.argsort(inv.reshape(-1), kind="stable")
            starts = np.searchsorted(inv.reshape(-1)[order], eid)
            ends = np.searchsorted(inv.reshape(-1)[order], eid, side="right")
            for j in range(2):  # an edge has at most 2 faces on a manifold mesh
                has = starts + j < ends
                n_rows.append(rows[has])
                n_cols.append(face_of[order[starts[has] + j]])
                n_w.append(np.ones(int(has.sum())))
            off += eid.size
        level = np.clip(np.ceil(np.max(np.linalg.norm(e_next, axis=-1), axis=1) / spacing).astype(int), 1, 64)
        for L in np.unique(level[level >= 3]):
            idx = np.nonzero(level == L)[0]
            bary = _interior_lattice(int(L))
            kb = bary.shape[0]
            rows = off + np.arange(idx.size * kb)
            for c in range(3):
                s_rows.append(rows)
                s_cols.append(np.repeat(F[idx, c], kb))
                s_w.append(np.tile(bary[:, c], idx.size))
            n_rows.append(rows)
            n_cols.append(np.repeat(idx, kb))
            n_w.append(np.ones(rows.size))
            sv.append(F[idx][:, np.argmax(bary, axis=1)].reshape(-1))
            off += rows.size
        self.F = F
        self.n_vertices = n
        self.Ws = csr_matrix((np.concatenate(s_w), (np.concatenate(s_rows), np.concatenate(s_cols))), shape=(off, n))
        self.Wn = csr_matrix((np.concatenate(n_w), (np.concatenate(n_rows), np.concatenate(n_cols))), shape=(off, m))
        self.sample_vertex = np.concatenate(sv)
        self.spacing = float(spacing)
        self.name = name

    def sample(self, V: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Samples (S, 3) and unit normals (S, 3) for posed vertices V (N, 3)."""
        V = np.asarray(V, dtype=np.float64)
        if V.shape != (self.n_vertices, 3):
            raise ValueError(f"{self.name}: posed vertices {V.shape} do not match the mesh's "
                             f"({self.n_vertices}, 3)")
        fn, _ = _face_normals(V, self.F)
        N = self.Wn @ fn
        return self.Ws @ V, N / np.maximum(np.linalg.norm(N, axis=1, keepdims=True), 1e-300)


@dataclass
class CollisionBody:
    """Distance queries against a posed triangle mesh.

    Attributes:
        V: (N, 3) vertices, metres; F: (M, 3) triangles.
        samples: (S, 3) surface samples; normals: (S, 3) their unit face normals.
        sample_vertex: (S,) index of the mesh vertex nearest (largest barycentric weight) each sample.
        spacing: sampling step on the surface, metres.
    """

    V: np.ndarray
    F: np.ndarray
    samples: np.ndarray
    normals: np.ndarray
    sample_vertex: np.ndarray
    spacing: float
    tree: cKDTree
    name: str = "body"

    @classmethod
    def build(cls, V: np.ndarray, F: np.ndarray, spacing: float = 0.02,
              region: tuple[np.ndarray, float] | None = None, name: str = "body") -> "CollisionBody":
        """Sample the mesh (outward-oriented triangles) and build the tree.

        Args:
            V, F: posed body mesh, (N, 3) metres and (M, 3) triangles with outward normals
                (counter-clockwise seen from outside).
            spacing: target distance between samples on the surface, metres.
            region: optional (centre (3,), radius) — only samples within the ball are kept.
        """
        return cls.from_sampler(SurfaceSampler(V, F, spacing, name), V, region)

    @classmethod
    def from_sampler(cls, sampler: SurfaceSampler, V: np.ndarray,
                     region: tuple[np.ndarray, float] | None = None) -> "CollisionBody":
        """Fast per-pose build: posed vertices V (N, 3) of the sampler's mesh.

        region: optional (centre (3,), radius) — only samples within the ball are kept.
        """
        V = np.asarray(V, dtype=np.float64)
        if not np.all(np.isfinite(V)):
            raise ValueError(f"{sampler.name}: posed vertices contain non-finite values")
        samples, normals = sampler.sample(V)
        sv = sampler.sample_vertex
        if region is not None:
            c, r = np.asarray(region[0], float), float(region[1])
            keep = np.sum((samples - c) ** 2, axis=1) <= r * r
            if not keep.any():
                raise ValueError(f"{sampler.name}: no surface sample within {r} m of {c}")
            samples, normals, sv = samples[keep], normals[keep], sv[keep]
        return cls(V, sampler.F, samples, normals, sv, sampler.spacing,
                   cKDTree(samples, leafsize=_LEAF_SIZE, balanced_tree=False, compact_nodes=False), sampler.name)

    def _query(self, points: np.ndarray, upper_bound: float | None = None
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(N, 3) points -> signed distance (N,), nearest sample index (N,), tangent-plane
        distance (N,), and a mask (N,) of points beyond ``upper_bound`` (index 0, distance +bound)."""
        P = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        if upper_bound is None:
            dist, idx = self.tree.query(P, k=1)
            far = np.zeros(P.shape[0], dtype=bool)
            any_far = False
        else:
            dist, idx = self.tree.query(P, k=1, distance_upper_bound=float(upper_bound))
            far = np.isinf(dist)
            any_far = any_true(far)
            if any_far:
                idx[far] = 0
        plane = einsum("ij,ij->i", P - self.samples.take(idx, axis=0), self.normals.take(idx, axis=0))
        sd = np.sign(plane) * np.maximum(np.abs(plane), dist - 0.5 * self.spacing)
        if any_far:
            sd[far] = float(upper_bound)
        return sd, idx, plane, far

    def signed_distance(self, points: np.ndarray, upper_bound: float | None = None) -> np.ndarray:
        """(N,) signed distances of (N, 3) points, metres, negative inside.

        With ``upper_bound``, points farther than it from every sample get ``+upper_bound``
        (faster; only correct for points known to be outside or near the surface).
        """
        return self._query(points, upper_bound)[0]

    def closest_points(self, points: np.ndarray) -> np.ndarray:
        """(N, 3) approximate closest surface points: projection onto the nearest sample's plane."""
        P = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        _, idx, plane, _ = self._query(P)
        return P - plane[:, None] * self.normals[idx]

    def push_out(self, points: np.ndarray, margin: float = 0.0, passes: int = 2,
                 upper_bound: float | None = None) -> np.ndarray:
        """(N, 3) points moved along the nearest sample's normal to signed distance >= margin.

        With ``upper_bound`` (> margin), points farther than it from every sample are taken to
        be outside and left alone (faster; wrong for points deep inside).
        """
        P = np.array(points, dtype=np.float64).reshape(-1, 3)
        rows = np.arange(P.shape[0])
        for _ in range(passes):
            sd, idx, plane, _ = self._query(P[rows], upper_bound)
            move = sd < margin
            if not any_true(move):
                break
            rows, idx, plane = rows[move], idx[move], plane[move]
            P[rows] += (margin - plane)[:, None] * self.normals[idx]
        return P

    def push_out_with_distance(self, points: np.ndarray, margin: float, upper_bound: float
                               ) -> tuple[np.ndarray, np.ndarray]:
        """One push-out pass (see :meth:`push_out`) that also returns distances.

        Returns the (N, 3) points and (N,) lower bounds of their signed distances afterwards:
        ``margin`` for the points moved, the signed distance for the others, and
        ``upper_bound - spacing / 2`` for points with no sample within ``upper_bound``.
        """
        P = np.array(points, dtype=np.float64).reshape(-1, 3)
        sd, idx, plane, far = self._query(P, upper_bound)
        move = true_indices(sd < margin)
        if move.size:
            P[move] += (margin - plane.take(move))[:, None] * self.normals.take(idx.take(move), axis=0)
            sd[move] = margin
        if any_true(far):
            sd[far] = float(upper_bound) - 0.5 * self.spacing
        return P, sd

    def nearest_vertex(self, points: np.ndarray) -> np.ndarray:
        """(N,) index of the body vertex nearest the closest sample of each (N, 3) point."""
        return self.sample_vertex[self._query(points)[1]]
