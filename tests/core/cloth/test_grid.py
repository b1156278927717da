"""core/cloth/grid.py: skirt grid from measures, placement, tube triangulation."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.cloth.grid import SkirtGrid, edge_lengths, grid_faces, skirt_from_measures
from drapecap.core.kinematics.twist import exp_so3


class TestSkirtFromMeasures:
    def test_radii_length_and_columns(self) -> None:
        g = skirt_from_measures(0.8, 1.4, 0.6, rings=20, columns=48, waist_height=0.05)
        rw, rh = 0.8 / (2 * np.pi), 1.4 / (2 * np.pi)
        r = np.linalg.norm(g.local[..., :2], axis=-1)
        np.testing.assert_allclose(r[0], rw, atol=1e-12)
        np.testing.assert_allclose(r[-1], rh, atol=1e-12)
        np.testing.assert_allclose(g.local[0, :, 2], 0.05, atol=1e-12)
        # slant length along every column
        np.testing.assert_allclose(g.rest_vertical.sum(axis=0), 0.6, atol=1e-12)
        # ring 0 is a regular 48-gon of the waist radius
        np.testing.assert_allclose(g.rest_horizontal[0], 2 * rw * np.sin(np.pi / 48), atol=1e-12)
        # column 0 in front (-Y), column 12 on the left (+X), column 24 behind (+Y)
        np.testing.assert_allclose(g.local[0, 0, :2], [0, -rw], atol=1e-12)
        np.testing.assert_allclose(g.local[0, 12, :2], [rw, 0], atol=1e-12)
        np.testing.assert_allclose(g.local[0, 24, :2], [0, rw], atol=1e-12)

    @pytest.mark.parametrize("args, field", [((0.0, 1.0, 0.5), "waist_circumference"),
                                             ((0.8, -1.0, 0.5), "hem_circumference"),
                                             ((0.8, 1.4, np.nan), "length"),
                                             ((0.5, 3.0, 0.2), "shorter")])
    def test_bad_measures(self, args, field) -> None:
        with pytest.raises(ValueError, match=field):
            skirt_from_measures(*args, name="test skirt")


class TestPlace:
    def test_round_trip_with_pelvis_transform(self) -> None:
        g = skirt_from_measures(0.8, 1.2, 0.5, 10, 24)
        T = np.eye(4)
        T[:3, :3] = exp_so3([0.1, -0.2, 0.8])
        T[:3, 3] = [0.3, -1.0, 0.95]
        W = g.place(T)
        back = (W - T[:3, 3]) @ T[:3, :3]
        np.testing.assert_allclose(back, g.local, atol=1e-12)
        v, h = edge_lengths(W)
        np.testing.assert_allclose(v, g.rest_vertical, atol=1e-12)
        np.testing.assert_allclose(h, g.rest_horizontal, atol=1e-12)

    def test_rejects_scaled_transform(self) -> None:
        g = skirt_from_measures(0.8, 1.2, 0.5, 10, 24, name="my skirt")
        with pytest.raises(ValueError, match="my skirt: pelvis_world"):
            g.place(np.diag([2.0, 1, 1, 1]))


class TestGridFaces:
    def test_count_indices_and_outward_normals(self) -> None:
        g = skirt_from_measures(0.8, 1.2, 0.5, 6, 16)
        F = grid_faces(6, 16)
        assert F.shape == (2 * 5 * 16, 3)
        assert F.min() == 0 and F.max() == 6 * 16 - 1
        V = g.local.reshape(-1, 3)
        n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
        centroid = V[F].mean(axis=1)
        outward = np.einsum("ij,ij->i", n[:, :2], centroid[:, :2])
        assert np.all(outward > 0)
        # every interior edge is shared by exactly two triangles (closed around, open at the rims)
        E = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
        _, counts = np.unique(E, axis=0, return_counts=True)
        assert set(np.unique(counts)) == {1, 2}
        assert np.count_nonzero(counts == 1) == 2 * 16


class TestFromLocal:
    def test_rejects_coincident_particles(self) -> None:
        P = np.zeros((3, 4, 3))
        with pytest.raises(ValueError, match="grid skirt: .*coincident"):
            SkirtGrid.from_local(P, name="grid skirt")

    def test_rejects_bad_shape(self) -> None:
        with pytest.raises(ValueError, match="rings >= 2"):
            SkirtGrid.from_local(np.zeros((1, 4, 3)))
