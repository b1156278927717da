"""core/calibration/pose2sim.py: Pose2Sim Calib.toml."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from drapecap.core.calibration import load_calibration

# cam 0 (int_cam01_img) of pose2sim_Calib_scene.toml, copied from the file
RVEC0 = [1.678784562972848, 1.031972654261743, -0.3910235872501538]
T0 = [0.2609476905995074, 0.9641586618892432, 2.932963441842366]
K0 = [[1671.5012042021037, 0.0, 564.6403499852015], [0.0, 1671.3866928599075, 933.0074897877159],
      [0.0, 0.0, 1.0]]
DIST0 = [-0.05310342256182765, 0.1510044676505964, -0.00011989435671705446, 0.0006503403122568441]


class TestReadPose2sim:
    def test_real_file_cam0_pinned(self, calib_dir: Path) -> None:
        rig = load_calibration(calib_dir / "pose2sim_Calib_scene.toml")
        assert rig.format == "pose2sim"
        assert rig.names == ["int_cam01_img", "int_cam02_img", "int_cam03_img", "int_cam04_img"]
        cam = rig.cameras[0]
        R = Rotation.from_rotvec(RVEC0).as_matrix()
        np.testing.assert_array_equal(cam.K, K0)
        np.testing.assert_array_equal(cam.dist, DIST0)
        np.testing.assert_allclose(cam.R, R, atol=1e-14)
        np.testing.assert_array_equal(cam.t, T0)
        np.testing.assert_allclose(cam.center, -R.T @ np.array(T0), atol=1e-13)
        assert cam.size == (1088, 1920) and cam.fisheye is False

    def test_nested_cameras_tables(self, tmp_path: Path) -> None:
        f = tmp_path / "Calib.toml"
        f.write_text('[cameras.left]\nsize = [640, 480]\nmatrix = [[500.0, 0.0, 319.5], [0.0, 500.0, 239.5], '
                     '[0.0, 0.0, 1.0]]\ndistortions = [0.0, 0.0, 0.0, 0.0]\nrotation = [0.0, 0.0, 0.0]\n'
                     'translation = [0.0, 0.0, 3.0]\nfisheye = false\n\n[metadata]\nadjusted = false\n')
        rig = load_calibration(f)
        assert rig.format == "pose2sim" and rig.names == ["left"]
        np.testing.assert_array_equal(rig.cameras[0].center, [0.0, 0.0, -3.0])

    def test_fisheye_flag(self, tmp_path: Path) -> None:
        f = tmp_path / "Calib.toml"
        f.write_text('[fish]\nname = "fish"\nsize = [800, 800]\nmatrix = [[300.0, 0.0, 399.5], [0.0, 300.0, 399.5], '
                     '[0.0, 0.0, 1.0]]\ndistortions = [0.1, 0.01, 0.0, 0.0]\nrotation = [0.0, 0.0, 0.0]\n'
                     'translation = [0.0, 0.0, 2.0]\nfisheye = true\n')
        cam = load_calibration(f).cameras[0]
        assert cam.fisheye is True
        np.testing.assert_array_equal(cam.dist, [0.1, 0.01, 0.0, 0.0])
