"""core/calibration/up_axis.py: rotating the world so the chosen up axis becomes +Z."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from drapecap.core.calibration import CalibrationError, UP_ROTATIONS, load_calibration
from drapecap.core.calibration.up_axis import apply_up, up_rotation

UP_VECTORS = {"+Z": [0, 0, 1], "-Z": [0, 0, -1], "+Y": [0, 1, 0], "-Y": [0, -1, 0], "+X": [1, 0, 0], "-X": [-1, 0, 0]}
# (x, y, z) = (1, 2, 3) after each rotation, as documented in up_axis.py
MAPPED_123 = {"+Z": [1, 2, 3], "-Z": [1, -2, -3], "+Y": [1, -3, 2], "-Y": [1, 3, -2], "+X": [-3, 2, 1], "-X": [3, 2, -1]}


class TestUpRotation:
    @pytest.mark.parametrize("up", sorted(UP_VECTORS))
    def test_proper_and_maps_up_to_z(self, up: str) -> None:
        A = up_rotation(up)
        np.testing.assert_allclose(A @ A.T, np.eye(3), atol=0)
        assert np.linalg.det(A) == pytest.approx(1.0, abs=1e-15)
        np.testing.assert_array_equal(A @ np.array(UP_VECTORS[up], float), [0.0, 0.0, 1.0])
        np.testing.assert_array_equal(A @ np.array([1.0, 2.0, 3.0]), MAPPED_123[up])

    def test_all_options_listed(self) -> None:
        assert sorted(UP_ROTATIONS) == sorted(UP_VECTORS)

    def test_unknown(self) -> None:
        with pytest.raises(CalibrationError, match=r"calib\.toml: up: unknown up axis 'Y'"):
            up_rotation("Y", "calib.toml")


class TestApplyUp:
    @pytest.mark.parametrize("up", sorted(UP_VECTORS))
    def test_projection_of_rotated_points_unchanged(self, calib_dir: Path, up: str) -> None:
        base = load_calibration(calib_dir / "pose2sim_Calib_scene.toml")
        rotated = load_calibration(calib_dir / "pose2sim_Calib_scene.toml", up=up)
        A = up_rotation(up)
        X = np.random.default_rng(3).uniform(-1.0, 1.0, (20, 3)) + [0.0, 0.0, 1.0]
        for a, b in zip(base.cameras, rotated.cameras, strict=True):
            np.testing.assert_allclose(b.project(X @ A.T), a.project(X), atol=1e-9)
            np.testing.assert_allclose(b.center, A @ a.center, atol=1e-14)
            np.testing.assert_array_equal(b.t, a.t)
        assert rotated.up == up

    def test_minus_y_pinned(self) -> None:
        from drapecap.core.camera import Camera

        cam = Camera("c", np.diag([500.0, 500.0, 1.0]), np.zeros(0), np.eye(3), [0.0, 0.0, 0.0], (640, 480))
        (out,) = apply_up([cam], "-Y")
        np.testing.assert_array_equal(out.R, [[1, 0, 0], [0, 0, -1], [0, 1, 0]])
        np.testing.assert_array_equal(out.optical_axis, [0.0, 1.0, 0.0])  # old +Z (forward) is new +Y
