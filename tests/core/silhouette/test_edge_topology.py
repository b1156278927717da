import numpy as np
import pytest

from drapecap.core.silhouette.edge_topology import build_edge_topology, validate_faces


class TestBuildEdgeTopology:
    def test_closed_cube(self, make_cube):
        v, f = make_cube()
        t = build_edge_topology(f, len(v))
        assert t.edges.shape == (18, 2) and (t.edges[:, 0] < t.edges[:, 1]).all()
        assert not t.boundary.any() and t.n_nonmanifold == 0
        # every edge's two faces really contain both of its vertices
        for (a, b), (f0, f1) in zip(t.edges, t.edge_faces):
            assert {a, b} <= set(f[f0]) and {a, b} <= set(f[f1]) and f0 != f1

    def test_euler_characteristic_of_sphere(self, make_icosphere):
        v, f = make_icosphere(3)
        t = build_edge_topology(f, len(v))
        assert len(v) - len(t.edges) + len(f) == 2

    def test_open_and_nonmanifold(self):
        f = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])
        t = build_edge_topology(f, 5)
        assert t.n_nonmanifold == 1
        assert t.boundary.sum() == 6
        e01 = np.flatnonzero((t.edges == [0, 1]).all(axis=1))[0]
        assert list(t.edge_faces[e01]) == [0, 1]


class TestValidateFaces:
    @pytest.mark.parametrize("faces,match", [(np.zeros((2, 4), int), r"\(M, 3\)"),
                                             (np.array([[0, 1, 7]]), "out of range"),
                                             (np.array([[0.0, 1.0, 2.0]]), "integer")])
    def test_rejects(self, faces, match):
        with pytest.raises(ValueError, match="skirt.*" + match):
            validate_faces(faces, 5, "skirt")
