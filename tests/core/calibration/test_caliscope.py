"""core/calibration/caliscope.py: Caliscope camera_array.toml."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from drapecap.core.calibration import load_calibration

INTRINSICS = ('size = [1280, 720]\nmatrix = [[900.0, 0.0, 640.0], [0.0, 900.0, 360.0], [0.0, 0.0, 1.0]]\n'
              'distortions = [0.1, -0.2, 0.0, 0.0, 0.05]\n')


class TestReadCaliscope:
    def test_real_file_cam0_pinned(self, calib_dir: Path) -> None:
        rig = load_calibration(calib_dir / "caliscope_camera_array.toml")
        assert rig.format == "caliscope" and rig.names == ["cam_0", "cam_1", "cam_2", "cam_3"]
        cam = rig.cameras[0]
        R = np.array([[0.028454458274723926, -0.8200005191342249, 0.571655046705523],
                      [-0.9915778577174362, -0.0954406312087065, -0.0875467760627629],
                      [0.12634752031121108, -0.5643493904790591, -0.8158100695487417]])
        t = np.array([-0.6425176710599999, 0.2628680995431283, 1.4515383168392715])
        np.testing.assert_array_equal(cam.R, R)
        np.testing.assert_array_equal(cam.t, t)
        np.testing.assert_allclose(cam.center, -R.T @ t, atol=1e-15)
        assert cam.K[1, 1] == 896.877811780321 and cam.dist.size == 5 and cam.size == (1280, 720)
        assert cam.extra["error"] == 0.19

    def test_real_session_copy_matches(self, calib_dir: Path, shared_data: Path) -> None:
        a = load_calibration(calib_dir / "caliscope_camera_array.toml")
        b = load_calibration(shared_data / "real" / "caliscope_charuco_4cam" / "camera_array.toml")
        for ca, cb in zip(a.cameras, b.cameras, strict=True):
            np.testing.assert_array_equal(ca.K, cb.K)
            np.testing.assert_array_equal(ca.R, cb.R)

    def test_rodrigues_rotation_and_ignore(self, tmp_path: Path) -> None:
        f = tmp_path / "camera_array.toml"
        f.write_text("[cameras.0]\ncam_id = 0\nignore = false\n" + INTRINSICS
                     + "rotation = [0.1, -0.2, 0.3]\ntranslation = [0.5, 0.0, 2.0]\n\n"
                     "[cameras.1]\ncam_id = 1\nignore = true\n" + INTRINSICS)
        rig = load_calibration(f)
        assert rig.names == ["cam_0"]
        assert any("cam_1" in w and "ignore" in w for w in rig.warnings)
        np.testing.assert_allclose(rig.cameras[0].R, Rotation.from_rotvec([0.1, -0.2, 0.3]).as_matrix(), atol=1e-14)

    def test_camera_without_extrinsics_at_origin(self, tmp_path: Path) -> None:
        f = tmp_path / "camera_array.toml"
        f.write_text("[cameras.0]\ncam_id = 0\n" + INTRINSICS)
        rig = load_calibration(f)
        np.testing.assert_array_equal(rig.cameras[0].R, np.eye(3))
        np.testing.assert_array_equal(rig.cameras[0].t, np.zeros(3))
        assert any("no extrinsics" in w for w in rig.warnings)

    def test_session_config_cam_tables(self, calib_dir: Path, shared_data: Path) -> None:
        config = shared_data / "real" / "caliscope_charuco_4cam" / "config.toml"
        rig = load_calibration(config)
        assert rig.format == "caliscope" and rig.names == ["cam_0", "cam_1", "cam_2", "cam_3"]
        ref = load_calibration(calib_dir / "caliscope_camera_array.toml")
        for a, b in zip(rig.cameras, ref.cameras, strict=True):
            np.testing.assert_array_equal(a.R, b.R)
            np.testing.assert_array_equal(a.t, b.t)
