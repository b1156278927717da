"""core/cloth/resample.py: a tube mesh resampled into a skirt grid."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.cloth.grid import skirt_from_measures
from drapecap.core.cloth.primitives import plane_mesh
from drapecap.core.cloth.resample import skirt_from_mesh, tube_axis
from drapecap.core.kinematics.twist import exp_so3

WAIST, HEM, LENGTH = 0.8, 1.4, 0.6
SRC_COLUMNS = 90  # the source mesh: a 90-gon frustum, finer than the grid


def _source(rings: int = 31) -> tuple[np.ndarray, np.ndarray]:
    g = skirt_from_measures(WAIST, HEM, LENGTH, rings, SRC_COLUMNS)
    return g.local.reshape(-1, 3), g.faces()


class TestSkirtFromMesh:
    def test_frustum_resamples_onto_the_measured_skirt(self) -> None:
        V, F = _source()
        g = skirt_from_mesh(V, F, rings=20, columns=48)
        ref = skirt_from_measures(WAIST, HEM, LENGTH, 20, 48)
        # the polygonal source lies inside the round frustum by at most its sagitta
        sagitta = HEM / (2 * np.pi) * (1 - np.cos(np.pi / SRC_COLUMNS))
        assert np.abs(g.local - ref.local).max() <= sagitta + 1e-9
        np.testing.assert_allclose(g.local[0, :, 2], 0.0, atol=1e-12)  # top rim = waistband

    def test_posed_mesh_with_pelvis_transform(self) -> None:
        V, F = _source()
        T = np.eye(4)
        T[:3, :3] = exp_so3([0.2, -0.1, 0.7])
        T[:3, 3] = [1.0, 2.0, 0.9]
        g = skirt_from_mesh(V @ T[:3, :3].T + T[:3, 3], F, 20, 48, pelvis_world=T)
        ref = skirt_from_mesh(V, F, 20, 48)
        np.testing.assert_allclose(g.local, ref.local, atol=1e-9)

    def test_uneven_tessellation_and_equal_arc_spacing(self) -> None:
        # rings of the source bunched near the waist: the grid still spaces rings evenly
        g0 = skirt_from_measures(WAIST, HEM, LENGTH, 31, SRC_COLUMNS)
        s = np.linspace(0, 1, 31) ** 2
        local = g0.local[0] + s[:, None, None] * (g0.local[-1] - g0.local[0])
        F = g0.faces()
        g = skirt_from_mesh(local.reshape(-1, 3), F, 10, 24)
        np.testing.assert_allclose(g.rest_vertical, LENGTH / 9, rtol=1e-3)

    def test_column_zero_is_in_front(self) -> None:
        V, F = _source()
        g = skirt_from_mesh(V, F, 5, 12)
        assert g.local[-1, 0, 1] < -0.2 and abs(g.local[-1, 0, 0]) < 1e-9  # -Y
        assert g.local[-1, 3, 0] > 0.2  # quarter turn counter-clockwise: +X (left)


class TestTubeAxis:
    def test_axis_points_up_through_the_centre(self) -> None:
        V, F = _source()
        c, a = tube_axis(V[::-1].copy(), (V.shape[0] - 1 - F))  # reversed vertex order
        np.testing.assert_allclose(a, [0, 0, 1], atol=1e-9)
        np.testing.assert_allclose(c[:2], 0, atol=1e-9)

    def test_rejects_a_flat_sheet(self) -> None:
        V, F = plane_mesh([0, 0, 0], [0, 0, 1], 1.0, 5)
        with pytest.raises(ValueError, match="sheet: not tube-shaped"):
            skirt_from_mesh(V, F, name="sheet")

    def test_rejects_a_lying_tube(self) -> None:
        V, F = _source()
        R = exp_so3([np.pi / 2, 0, 0])
        with pytest.raises(ValueError, match="not roughly vertical"):
            skirt_from_mesh(V @ R.T, F)
