"""core/cloth/primitives.py: test meshes and the exact solid-cylinder distance."""

from __future__ import annotations

import numpy as np

from drapecap.core.cloth.primitives import capped_cylinder_sd, cylinder_mesh, legs_body, plane_mesh


class TestCylinderMesh:
    def test_closed_and_outward(self) -> None:
        V, F = cylinder_mesh([0, 0, 0], [0, 0, 1], 0.1, rings=4, segments=10)
        vol = np.einsum("ij,ij->i", V[F[:, 0]], np.cross(V[F[:, 1]], V[F[:, 2]])).sum() / 6
        area = 0.5 * 10 * 0.1**2 * np.sin(2 * np.pi / 10)  # the 10-gon
        assert abs(vol - area) < 1e-12  # positive: outward winding


class TestPlaneMesh:
    def test_faces_the_normal(self) -> None:
        n = np.array([0.0, -0.5, 1.0]) / np.sqrt(1.25)
        V, F = plane_mesh([0, 0, 0], n, 2.0, 5)
        fn = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
        fn /= np.linalg.norm(fn, axis=1, keepdims=True)
        np.testing.assert_allclose(fn, np.broadcast_to(n, fn.shape), atol=1e-12)


class TestCappedCylinderSd:
    def test_pinned_values(self) -> None:
        P = np.array([[0.3, 0, 0.5], [0, 0, 0.5], [0, 0, 1.2], [0.13, 0, 1.04]])
        np.testing.assert_allclose(capped_cylinder_sd(P, [0, 0, 0], [0, 0, 1], 0.1),
                                   [0.2, -0.1, 0.2, 0.05], atol=1e-12)


class TestLegsBody:
    def test_flexion_swings_the_foot_forward(self) -> None:
        _, _, bones, axes = legs_body(hip_flexion_deg=(90.0, 0.0), hip_abduction_deg=(0.0, 30.0))
        np.testing.assert_allclose(axes[0, 1], [0.1, -0.8, 0.85], atol=1e-12)  # left foot in front (-Y)
        assert axes[1, 1, 0] < -0.1 - 0.3  # right leg abducted outward (-X)
        assert set(np.unique(bones)) == {0, 1}
