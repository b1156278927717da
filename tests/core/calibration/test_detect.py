"""core/calibration/detect.py: format detection from content."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from drapecap.core.calibration import CalibrationError, detect_format, load_calibration


class TestDetectFormat:
    def test_every_fixture(self, fixture_file: tuple[Path, tuple[str, int, str]]) -> None:
        path, (fmt, _, _) = fixture_file
        assert detect_format(path) == fmt

    @pytest.mark.parametrize("name, new_name, fmt", [
        ("pose2sim_Calib_scene.toml", "calib.txt", "pose2sim"),
        ("qualisys_pose2sim_demo.qca.txt", "rig.xml", "qualisys"),
        ("opencv_sample_out_camera_data.yml", "camera.txt", "opencv"),
        ("anipose_7cam_calibration.toml", "anipose.cfg", "anipose"),
    ])
    def test_content_not_extension(self, calib_dir: Path, tmp_path: Path, name: str, new_name: str,
                                   fmt: str) -> None:
        shutil.copy(calib_dir / name, tmp_path / new_name)
        assert detect_format(tmp_path / new_name) == fmt

    def test_our_export_is_pose2sim(self, tmp_path: Path) -> None:
        f = tmp_path / "x.toml"
        f.write_text('[cam_1]\nname = "a"\nsize = [ 640, 480]\nmatrix = [ [ 500.0, 0.0, 319.5], [ 0.0, 500.0, 239.5], '
                     '[ 0.0, 0.0, 1.0]]\ndistortions = [ 0.0, 0.0, 0.0, 0.0]\nrotation = [ 0.0, 0.0, 0.0]\n'
                     'translation = [ 0.0, 0.0, 2.0]\nfisheye = false\n')
        assert detect_format(f) == "pose2sim"

    def test_unknown_text(self, tmp_path: Path) -> None:
        f = tmp_path / "notes.txt"
        f.write_text("just some notes\nabout a shoot\n")
        with pytest.raises(CalibrationError, match=r"notes\.txt: unknown calibration format"):
            detect_format(f)


class TestFmtOverride:
    def test_override_skips_detection(self, calib_dir: Path) -> None:
        rig = load_calibration(calib_dir / "freemocap_test_camera_calibration.toml", fmt="anipose")
        assert rig.format == "anipose" and len(rig.cameras) == 3

    def test_unknown_fmt(self, calib_dir: Path) -> None:
        with pytest.raises(CalibrationError, match=r"pose2sim_Calib_scene\.toml: fmt: unknown format 'blender'"):
            load_calibration(calib_dir / "pose2sim_Calib_scene.toml", fmt="blender")
