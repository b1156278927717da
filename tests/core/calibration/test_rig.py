"""core/calibration/rig.py: Rig lookup and make_camera's error wrapping."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from drapecap.core.calibration import CalibrationError, load_calibration
from drapecap.core.calibration.rig import make_camera


class TestRigCamera:
    def test_lookup_and_missing(self, calib_dir: Path) -> None:
        rig = load_calibration(calib_dir / "qualisys_pose2sim_demo.qca.txt")
        assert rig.camera("cam03") is rig.cameras[2]
        with pytest.raises(KeyError, match=r"no camera 'cam9'; available: 'cam01', 'cam02', 'cam03', 'cam04'"):
            rig.camera("cam9")

    def test_fields(self, calib_dir: Path) -> None:
        rig = load_calibration(calib_dir / "pose2sim_Calib_scene.toml", up="-Y")
        assert rig.source == calib_dir / "pose2sim_Calib_scene.toml"
        assert (rig.format, rig.units, rig.up, rig.warnings) == ("pose2sim", "m", "-Y", [])


class TestMakeCamera:
    def test_wraps_camera_model_error(self) -> None:
        with pytest.raises(CalibrationError, match=r"^c\.toml: camera 'a': dist 3 coefficients"):
            make_camera(Path("c.toml"), "a", np.eye(3), np.zeros(3), np.eye(3), np.zeros(3), (10, 10))
