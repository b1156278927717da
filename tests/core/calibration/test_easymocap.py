"""core/calibration/easymocap.py: EasyMocap intri.yml + extri.yml."""

from __future__ import annotations

import shutil
from pathlib import Path

import cv2
import numpy as np
import pytest

from drapecap.core.calibration import CalibrationError, load_calibration
from drapecap.core.calibration.easymocap import partner

# camera "2" of easymocap_anerf/extri.yml, copied from the file (Rot_2 row-major, T_2)
ROT2 = np.array([9.5383667805952432e-01, 3.0023724952507469e-01, 7.2928448488105424e-03,
                 6.0251049064595621e-02, -1.6751186826246167e-01, -9.8402722781325280e-01,
                 -2.9421999027086260e-01, 9.3904066365032224e-01, -1.7786857321116567e-01]).reshape(3, 3)
T2 = np.array([1.3811055048575024e-01, 1.3941702782968118e-01, 5.8653820170920312e+00])


def _write_fs(path: Path, entries: dict[str, object]) -> None:
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_WRITE)
    for key, value in entries.items():
        if key == "names":
            fs.startWriteStruct("names", cv2.FILE_NODE_SEQ)
            for n in value:  # type: ignore[union-attr]
                fs.write("", n)
            fs.endWriteStruct()
        else:
            fs.write(key, np.asarray(value, dtype=np.float64))
    fs.release()


class TestPartner:
    def test_swaps_intri_and_extri(self) -> None:
        assert partner(Path("/a/intri.yml")) == Path("/a/extri.yml")
        assert partner(Path("/a/extri.yml")) == Path("/a/intri.yml")

    def test_other_name_is_an_error(self) -> None:
        with pytest.raises(CalibrationError, match="cams.yml"):
            partner(Path("cams.yml"))


class TestReadEasymocap:
    def test_anerf_pair_camera2_pinned(self, calib_dir: Path) -> None:
        rig = load_calibration(calib_dir / "easymocap_anerf" / "intri.yml")
        assert rig.format == "easymocap" and rig.names == ["2", "3", "4", "5", "6", "7"]
        cam = rig.camera("2")
        np.testing.assert_array_equal(cam.R, ROT2)
        np.testing.assert_array_equal(cam.t, T2)
        np.testing.assert_allclose(cam.center, -ROT2.T @ T2, atol=1e-15)
        assert cam.K[0, 0] == 1.2705470221290213e+03 and cam.K[1, 2] == 540.0
        assert cam.size == (1920, 1080)
        assert not any("differ" in w for w in rig.warnings)  # Rot_n and R_n agree in this file

    def test_extri_finds_intri(self, calib_dir: Path) -> None:
        a = load_calibration(calib_dir / "easymocap_anerf" / "intri.yml")
        b = load_calibration(calib_dir / "easymocap_anerf" / "extri.yml")
        for ca, cb in zip(a.cameras, b.cameras, strict=True):
            np.testing.assert_array_equal(ca.K, cb.K)
            np.testing.assert_array_equal(ca.R, cb.R)

    def test_intri_alone_at_origin_with_warning(self, calib_dir: Path) -> None:
        rig = load_calibration(calib_dir / "easymocap_intri.yml")
        assert rig.names == [str(i) for i in range(1, 9)]
        assert any("extrinsics missing" in w for w in rig.warnings)
        for cam in rig.cameras:
            np.testing.assert_array_equal(cam.R, np.eye(3))
            np.testing.assert_array_equal(cam.t, np.zeros(3))
        np.testing.assert_array_equal(rig.cameras[3].K, [[9.1665997341043840e+02, 0.0, 9.5547887626827935e+02],
                                                         [0.0, 9.8855809176036394e+02, 5.5038850358905097e+02],
                                                         [0.0, 0.0, 1.0]])

    def test_rodrigues_used_without_rot(self, tmp_path: Path) -> None:
        K = [[1000.0, 0, 959.5], [0, 1000.0, 539.5], [0, 0, 1]]
        _write_fs(tmp_path / "intri.yml", {"names": ["a"], "K_a": K, "dist_a": [[0.0] * 5]})
        _write_fs(tmp_path / "extri.yml", {"names": ["a"], "R_a": [[0.0], [0.5], [0.0]], "T_a": [[0.0], [0.0], [4.0]]})
        cam = load_calibration(tmp_path / "intri.yml").cameras[0]
        np.testing.assert_allclose(cam.R, [[np.cos(0.5), 0, np.sin(0.5)], [0, 1, 0], [-np.sin(0.5), 0, np.cos(0.5)]],
                                   atol=1e-15)
        np.testing.assert_array_equal(cam.t, [0.0, 0.0, 4.0])

    def test_extri_without_intri(self, tmp_path: Path, calib_dir: Path) -> None:
        shutil.copy(calib_dir / "easymocap_anerf" / "extri.yml", tmp_path / "extri.yml")
        with pytest.raises(CalibrationError, match=r"extri\.yml: no intrinsics file intri\.yml"):
            load_calibration(tmp_path / "extri.yml")
