"""core/mesh/distance.py: mesh validation, outward winding and exact closest points on triangles."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.mesh import check_mesh, closest_on_triangles, exact_distance, orient_outward
from drapecap.core.cloth.primitives import cylinder_mesh, plane_mesh

A, B, C = np.array([0.0, 0, 0]), np.array([1.0, 0, 0]), np.array([0.0, 1, 0])


class TestClosestOnTriangles:
    @pytest.mark.parametrize("p, q", [((0.2, 0.3, 0.7), (0.2, 0.3, 0)),      # face interior
                                      ((-1.0, -2.0, 0.5), (0, 0, 0)),        # vertex A
                                      ((3.0, -1.0, 0.0), (1, 0, 0)),         # vertex B
                                      ((0.5, -0.4, 0.1), (0.5, 0, 0)),       # edge AB
                                      ((-0.3, 0.6, 0.0), (0, 0.6, 0)),       # edge AC
                                      ((1.0, 1.0, 0.2), (0.5, 0.5, 0))])     # edge BC
    def test_regions(self, p, q) -> None:
        out = closest_on_triangles(np.array(p), A, B, C)
        np.testing.assert_allclose(out, q, atol=1e-12)


class TestExactDistance:
    def test_square_of_two_triangles(self) -> None:
        V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
        F = np.array([[0, 1, 2], [0, 2, 3]])
        P = np.array([[0.5, 0.5, 0.3], [2.0, 0.5, 0.0], [-1.0, -1.0, 1.0]])
        np.testing.assert_allclose(exact_distance(P, V, F), [0.3, 1.0, np.sqrt(3)], atol=1e-12)


class TestCheckMesh:
    def test_errors_name_the_mesh_and_field(self) -> None:
        V = np.zeros((4, 3))
        with pytest.raises(ValueError, match="legs: face index out of range"):
            check_mesh(V, np.array([[0, 1, 4]]), "legs")
        with pytest.raises(ValueError, match="legs: faces must be integer"):
            check_mesh(V, np.array([[0.0, 1, 2]]), "legs")
        with pytest.raises(ValueError, match="legs: vertices must be"):
            check_mesh(np.zeros((4, 2)), np.array([[0, 1, 2]]), "legs")


class TestOrientOutward:
    def test_fixes_an_inward_part_with_a_reversed_cap(self) -> None:
        V, F = cylinder_mesh([0, 0, 0], [0, 0, 1], 0.1, rings=5, segments=12)
        V2, F2 = cylinder_mesh([1, 0, 0], [1, 0, 1], 0.1, rings=5, segments=12)
        bad = F[:, [0, 2, 1]].copy()  # part 1 wound inward ...
        bad[-12:] = F[-12:]           # ... except its top cap
        mesh_F = np.vstack([bad, F2 + len(V)])
        out, flipped = orient_outward(np.vstack([V, V2]), mesh_F)
        np.testing.assert_array_equal(out[: len(F)], F)  # back to the outward original
        np.testing.assert_array_equal(out[len(F):], F2 + len(V))  # the good part untouched
        assert flipped == len(F) - 12

    def test_open_part_keeps_the_majority_winding(self) -> None:
        V, F = plane_mesh([0, 0, 0], [0, 0, 1], 1.0, 5)
        mixed = F.copy()
        mixed[:3] = mixed[:3][:, [0, 2, 1]]
        out, flipped = orient_outward(V, mixed)
        np.testing.assert_array_equal(out, F)
        assert flipped == 3
