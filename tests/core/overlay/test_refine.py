"""core/overlay/refine.py: crack-free edge splitting until projected edges are short."""

from __future__ import annotations

import numpy as np

from drapecap.core.overlay.refine import refine_for_distortion, split_long_edges, unique_edges
from drapecap.core.silhouette import build_edge_topology

from ..silhouette.conftest import icosphere
from .conftest import TRIANGLE_UV, lift, pinhole


def area_normals(v: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """(T, 3) area-weighted normals (half the cross product)."""
    return 0.5 * np.cross(v[tri[:, 1]] - v[tri[:, 0]], v[tri[:, 2]] - v[tri[:, 0]])


class TestUniqueEdges:
    def test_two_triangles_share_one_edge(self):
        edges, edge_of = unique_edges(np.array([[0, 1, 2], [2, 1, 3]]), 4)
        assert len(edges) == 5
        assert edge_of[0, 1] == edge_of[1, 0]           # edge 1-2 of both triangles
        assert np.all(edges[:, 0] < edges[:, 1])


class TestSplitLongEdges:
    def test_split_patterns_keep_area_and_winding(self):
        v = np.array([[0.0, 0, 0], [2, 0, 0], [0, 2, 0]])
        tri = np.array([[0, 1, 2]])
        edges, edge_of = unique_edges(tri, 3)
        total = area_normals(v, tri).sum(axis=0)
        for split in ([0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0, 1, 1], [1, 0, 1], [1, 1, 1]):
            long_edge = np.zeros(len(edges), bool)
            long_edge[edge_of[0][np.array(split, bool)]] = True
            v2, t2 = split_long_edges(v, tri, long_edge, edges, edge_of)
            assert len(v2) == 3 + sum(split)
            assert len(t2) == 1 + sum(split)
            n = area_normals(v2, t2)
            assert np.all(n[:, 2] > 0), split                    # every piece keeps the winding
            np.testing.assert_allclose(n.sum(axis=0), total, atol=1e-12)

    def test_midpoints_are_edge_midpoints(self):
        v = np.array([[0.0, 0, 0], [2, 0, 0], [0, 2, 0]])
        tri = np.array([[0, 1, 2]])
        edges, edge_of = unique_edges(tri, 3)
        v2, _ = split_long_edges(v, tri, np.ones(3, bool), edges, edge_of)
        assert {tuple(p) for p in v2[3:]} == {(1.0, 0.0, 0.0), (1.0, 1.0, 0.0), (0.0, 1.0, 0.0)}


class TestRefineForDistortion:
    def test_pinhole_returns_mesh_unchanged(self):
        v, tri = lift(TRIANGLE_UV), np.array([[0, 1, 2]])
        v2, t2 = refine_for_distortion(v, tri, pinhole(), max_edge_px=1.0)
        assert np.array_equal(v2, v) and np.array_equal(t2, tri)

    def test_edges_end_short_and_closed_mesh_stays_closed(self):
        cam = pinhole(dist=(-0.3, 0.05, 0.0, 0.0))
        v, tri = icosphere(1, radius=0.6, center=(0.0, 0.0, 2.5))
        v2, t2 = refine_for_distortion(v, tri, cam, max_edge_px=8.0)
        assert len(t2) > len(tri)
        edges, _ = unique_edges(t2, len(v2))
        uv = cam.project(v2)
        assert np.linalg.norm(uv[edges[:, 0]] - uv[edges[:, 1]], axis=1).max() <= 8.0
        topo = build_edge_topology(t2, len(v2))
        assert not topo.boundary.any() and topo.n_nonmanifold == 0   # no T-junction cracks
        np.testing.assert_allclose(area_normals(v2, t2).sum(axis=0), 0.0, atol=1e-12)

    def test_max_levels_bounds_the_work(self):
        cam = pinhole(dist=(-0.3, 0.0, 0.0, 0.0))
        v, tri = lift(TRIANGLE_UV), np.array([[0, 1, 2]])
        _, t1 = refine_for_distortion(v, tri, cam, max_edge_px=0.01, max_levels=1)
        _, t2 = refine_for_distortion(v, tri, cam, max_edge_px=0.01, max_levels=2)
        assert (len(t1), len(t2)) == (4, 16)
