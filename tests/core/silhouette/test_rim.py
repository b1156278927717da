import numpy as np

from drapecap.core.silhouette.edge_topology import build_edge_topology
from drapecap.core.silhouette.rim import contour_generator_edges, front_facing, select_rim


class TestFrontFacing:
    def test_cube_from_minus_z(self, make_cube):
        v, f = make_cube()
        front = front_facing(v, f, np.array([0.0, 0.0, -4.0]))
        normals = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
        assert (front == (normals[:, 2] < -0.5)).all() and front.sum() == 2


class TestContourGeneratorEdges:
    def test_cube_front_face_outline(self, make_cube):
        v, f = make_cube()
        t = build_edge_topology(f, len(v))
        front = front_facing(v, f, np.array([0.0, 0.0, -4.0]))
        cand = contour_generator_edges(t, front, np.ones(len(f), bool))
        assert cand.sum() == 4
        assert np.allclose(v[t.edges[cand]][..., 2], -0.5)   # the front square's four edges

    def test_dropped_neighbour_and_open_border(self):
        f = np.array([[0, 1, 2], [2, 1, 3]])
        t = build_edge_topology(f, 4)
        front = np.array([True, True])
        assert contour_generator_edges(t, front, np.array([True, True])).sum() == 4     # open border only
        assert contour_generator_edges(t, front, np.array([True, False])).sum() == 3    # face 1 dropped


class TestSelectRim:
    def test_tolerance(self):
        t = build_edge_topology(np.array([[0, 1, 2]]), 3)
        uv = np.array([[10.0, 10.0], [10.6, 20.0], [30.0, 30.0]])
        v = np.arange(9.0).reshape(3, 3)
        contour = [np.array([[10.0, 10.0], [10.0, 20.0]])]
        r = select_rim(v, uv, np.ones(3, bool), t, contour, 1.0)
        assert list(r.vertex_ids) == [0, 1]
        np.testing.assert_allclose(r.contour_distance, [0.0, 0.6])
        np.testing.assert_array_equal(r.points, v[:2])
        assert len(select_rim(v, uv, np.ones(3, bool), t, [], 1.0)) == 0


class TestOpenTubeRim:
    def test_hem_and_side_generators(self, make_axis_camera):
        from drapecap.core.silhouette.silhouette_renderer import SilhouetteRenderer
        n, rings = 64, 13
        t = np.linspace(0, 2 * np.pi, n, endpoint=False)
        y = np.linspace(-0.3, 0.3, rings)
        v = np.array([[0.3 * np.cos(a), yy, 0.3 * np.sin(a)] for yy in y for a in t])
        f = []
        for r in range(rings - 1):
            for i in range(n):
                a, b = r * n + i, r * n + (i + 1) % n
                c, d = a + n, b + n
                f += [(a, c, b), (b, c, d)]
        s = SilhouetteRenderer(np.array(f), len(v)).render(v, make_axis_camera(4.0))
        ring = s.rim.vertex_ids // n
        assert {0, rings - 1} <= set(ring.tolist())                     # hem vertices on the outline
        sides = s.rim.vertex_ids[(ring > 0) & (ring < rings - 1)] % n
        assert set(sides.tolist()) <= {0, n // 2, 1, n - 1, n // 2 - 1, n // 2 + 1}   # x = ±r generators
        assert len(sides) >= 2 * (rings - 2)
