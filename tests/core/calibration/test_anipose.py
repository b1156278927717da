"""core/calibration/anipose.py: anipose calibration.toml and FreeMoCap's variant."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from drapecap.core.calibration import load_calibration


def _table(key: str, name: str, tx: float) -> str:
    return (f'[{key}]\nname = "{name}"\nsize = [ 1440, 1080,]\n'
            'matrix = [ [ 1800.0, 0.0, 719.5,], [ 0.0, 1800.0, 539.5,], [ 0.0, 0.0, 1.0,],]\n'
            'distortions = [ -0.1, 0.0, 0.0, 0.0, 0.0,]\nrotation = [ 0.0, 0.0, 0.0,]\n'
            f'translation = [ {tx}, 0.0, 2000.0,]\n\n')


class TestReadAnipose:
    def test_real_file_cam0_pinned(self, calib_dir: Path) -> None:
        rig = load_calibration(calib_dir / "anipose_7cam_calibration.toml")
        assert rig.format == "anipose"
        assert rig.names == ["cam088", "cam091", "cam581", "cam592", "cam593", "cam712", "cam746"]
        cam = rig.camera("cam091")
        rvec = [-0.22567280935134637, -2.982027267048808, 0.38741210057825076]
        t_mm = np.array([117.3672986155046, 262.4968784063239, 1478.8177605708502])
        R = Rotation.from_rotvec(rvec).as_matrix()
        np.testing.assert_allclose(cam.R, R, atol=1e-13)
        np.testing.assert_allclose(cam.t, t_mm / 1000, rtol=1e-15)
        np.testing.assert_allclose(cam.center, -R.T @ t_mm / 1000, atol=1e-12)
        assert cam.K[0, 0] == 1935.9928441823383 and cam.K[0, 2] == 719.5 and cam.size == (1440, 1080)
        assert cam.extra["source_name"] == "cam_1"

    def test_natural_order_of_cam_n(self, tmp_path: Path) -> None:
        f = tmp_path / "calibration.toml"
        f.write_text(_table("cam_10", "ten", 30.0) + _table("cam_2", "two", 20.0) + _table("cam_1", "one", 10.0)
                     + "[metadata]\nadjusted = false\nerror = 0.5\n")
        rig = load_calibration(f, units="mm")
        assert rig.format == "anipose"
        assert rig.names == ["one", "two", "ten"]
        np.testing.assert_allclose([c.t[0] for c in rig.cameras], [0.01, 0.02, 0.03], rtol=1e-15)

    def test_freemocap_real_file_pinned(self, calib_dir: Path) -> None:
        rig = load_calibration(calib_dir / "freemocap_test_camera_calibration.toml")
        assert rig.format == "freemocap"
        assert [n[-4:] for n in rig.names] == ["Cam1", "Cam2", "Cam3"]
        np.testing.assert_array_equal(rig.cameras[0].t, [0.0, 0.0, 0.0])
        np.testing.assert_allclose(rig.cameras[1].t, np.array([-2512.748578975975, -645.7397803840619,
                                                               738.92329282478]) / 1000, rtol=1e-15)
        assert rig.cameras[2].K[0, 0] == 878.9324172936297 and rig.cameras[2].size == (720, 1280)
