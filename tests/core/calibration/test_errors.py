"""core/calibration/errors.py and bad input everywhere: CalibrationError names the file and the field/camera."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from drapecap.core.calibration import CalibrationError, load_calibration
from drapecap.core.calibration.errors import fail, where


@pytest.fixture
def pose2sim_text(calib_dir: Path) -> str:
    return (calib_dir / "pose2sim_Calib_scene.toml").read_text()


class TestWhere:
    def test_parts(self) -> None:
        assert where("/a/b/calib.toml") == "calib.toml"
        assert where("calib.toml", "cam02", "matrix") == "calib.toml: camera 'cam02': matrix"
        assert where("calib.toml", field="units") == "calib.toml: units"

    def test_fail_is_value_error(self) -> None:
        err = fail("calib.toml", "expected 3x3, got 2x3", "cam02", "matrix")
        assert isinstance(err, ValueError)
        assert str(err) == "calib.toml: camera 'cam02': matrix: expected 3x3, got 2x3"


class TestBadInput:
    def test_truncated_toml_mid_value(self, tmp_path: Path, pose2sim_text: str) -> None:
        f = tmp_path / "calib.toml"
        cut = pose2sim_text.index("[int_cam02_img]") + 200  # inside the matrix array
        f.write_text(pose2sim_text[:cut])
        with pytest.raises(CalibrationError, match=r"^calib\.toml: invalid TOML in table \[int_cam02_img\]"):
            load_calibration(f)

    def test_truncated_toml_at_line(self, tmp_path: Path, pose2sim_text: str) -> None:
        f = tmp_path / "calib.toml"
        cut = pose2sim_text.index("rotation", pose2sim_text.index("[int_cam02_img]"))
        f.write_text(pose2sim_text[:cut])
        with pytest.raises(CalibrationError, match=r"^calib\.toml: camera 'int_cam02_img': rotation: missing$"):
            load_calibration(f)

    def test_matrix_wrong_shape(self, tmp_path: Path, pose2sim_text: str) -> None:
        f = tmp_path / "calib.toml"
        row = "[ 0.0, 1675.4079150009259, 937.7259328417255], "
        assert row in pose2sim_text
        f.write_text(pose2sim_text.replace(row, "", 1))
        with pytest.raises(CalibrationError,
                           match=r"^calib\.toml: camera 'int_cam02_img': matrix: expected 3x3, got 2x3$"):
            load_calibration(f)

    def test_non_numeric_entry(self, tmp_path: Path, pose2sim_text: str) -> None:
        f = tmp_path / "calib.toml"
        f.write_text(pose2sim_text.replace("translation = [ -0.16526980322189794", 'translation = [ "abc"', 1))
        with pytest.raises(CalibrationError,
                           match=r"^calib\.toml: camera 'int_cam02_img': translation: non-numeric entry 'abc'$"):
            load_calibration(f)

    def test_not_a_rotation(self, tmp_path: Path, pose2sim_text: str) -> None:
        f = tmp_path / "calib.toml"
        f.write_text(pose2sim_text.replace("rotation = [ 1.3578601662680128, 1.5796573692170839, -1.1822007045082419]",
                                           "rotation = [[1.0, 0, 0], [0, 2.0, 0], [0, 0, 1]]", 1))
        with pytest.raises(CalibrationError, match=r"^calib\.toml: camera 'int_cam02_img': rotation: is not a rotation"):
            load_calibration(f)

    def test_xml_without_cameras(self, tmp_path: Path) -> None:
        f = tmp_path / "rig.qca.txt"
        f.write_text('<?xml version="1.0"?>\n<calibration type="regular"><cameras></cameras></calibration>\n')
        with pytest.raises(CalibrationError, match=r"^rig\.qca\.txt: no cameras"):
            load_calibration(f)

    def test_xml_non_numeric_attribute(self, tmp_path: Path, calib_dir: Path) -> None:
        f = tmp_path / "rig.qca.txt"
        text = (calib_dir / "qualisys_pose2sim_demo.qca.txt").read_text()
        f.write_text(text.replace('focalLengthU="107118.695313"', 'focalLengthU="abc"'))
        with pytest.raises(CalibrationError,
                           match=r"^rig\.qca\.txt: camera 'cam02': <intrinsic> focalLengthU: non-numeric entry 'abc'$"):
            load_calibration(f)

    def test_unknown_format(self, tmp_path: Path) -> None:
        f = tmp_path / "take.csv"
        f.write_text("frame,x,y\n0,1,2\n")
        with pytest.raises(CalibrationError, match=r"^take\.csv: unknown calibration format"):
            load_calibration(f)

    def test_missing_file(self, tmp_path: Path) -> None:
        with pytest.raises(CalibrationError, match=r"^nothere\.toml: file not found \(.*nothere\.toml\)$"):
            load_calibration(tmp_path / "nothere.toml")

    def test_extri_camera_missing_from_intri(self, tmp_path: Path, calib_dir: Path) -> None:
        shutil.copy(calib_dir / "easymocap_anerf" / "intri.yml", tmp_path / "intri.yml")
        extri = (calib_dir / "easymocap_anerf" / "extri.yml").read_text()
        extri = extri.replace('   - "7"\n', '   - "7"\n   - "9"\n', 1)
        extri += "T_9: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ 0., 0., 1. ]\n"
        (tmp_path / "extri.yml").write_text(extri)
        with pytest.raises(CalibrationError, match=r"^extri\.yml: camera '9': not in intri\.yml"):
            load_calibration(tmp_path / "intri.yml")

    def test_intri_camera_missing_from_extri(self, tmp_path: Path, calib_dir: Path) -> None:
        shutil.copy(calib_dir / "easymocap_intri.yml", tmp_path / "intri.yml")
        shutil.copy(calib_dir / "easymocap_anerf" / "extri.yml", tmp_path / "extri.yml")
        with pytest.raises(CalibrationError, match=r"^extri\.yml: camera '1': no Rot_1 or R_1$"):
            load_calibration(tmp_path / "intri.yml")

    def test_broken_filestorage(self, tmp_path: Path) -> None:
        f = tmp_path / "intri.yml"
        f.write_text("%YAML:1.0\nK_1: !!opencv-matrix\n   rows: 3\n   cols: [\n")
        with pytest.raises(CalibrationError, match=r"^intri\.yml: invalid OpenCV FileStorage"):
            load_calibration(f)

    def test_wrong_forced_format(self, calib_dir: Path) -> None:
        with pytest.raises(CalibrationError, match=r"^qualisys_pose2sim_demo\.qca\.txt: invalid TOML"):
            load_calibration(calib_dir / "qualisys_pose2sim_demo.qca.txt", fmt="pose2sim")

    def test_bad_camera_model_names_file(self, tmp_path: Path, pose2sim_text: str) -> None:
        f = tmp_path / "calib.toml"
        f.write_text(pose2sim_text.replace("[ 1671.5012042021037, 0.0,", "[ -1671.5, 0.0,", 1))
        with pytest.raises(CalibrationError, match=r"^calib\.toml: camera 'int_cam01_img': K focal lengths must be"):
            load_calibration(f)
