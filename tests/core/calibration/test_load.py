"""core/calibration/load.py: load_calibration on every real file."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from drapecap.core.calibration import CalibrationError, load_calibration


class TestLoadCalibration:
    def test_every_fixture(self, fixture_file: tuple[Path, tuple[str, int, str]]) -> None:
        path, (fmt, count, unit) = fixture_file
        rig = load_calibration(path)
        assert (rig.format, len(rig.cameras), rig.units, rig.up) == (fmt, count, unit, "+Z")
        assert rig.source == path
        assert len(set(rig.names)) == count
        for cam in rig.cameras:
            np.testing.assert_allclose(cam.R @ cam.R.T, np.eye(3), atol=1e-12, err_msg=cam.name)
            assert np.linalg.det(cam.R) == pytest.approx(1.0, abs=1e-12)
            json.dumps(cam.extra)
            assert all(isinstance(w, str) for w in rig.warnings)

    def test_metres_after_import(self, calib_dir: Path) -> None:
        spreads = {}
        for name in ("anipose_7cam_calibration.toml", "freemocap_test_camera_calibration.toml",
                     "qualisys_pose2sim_demo.qca.txt", "pose2sim_Calib_scene.toml"):
            c = np.array([cam.center for cam in load_calibration(calib_dir / name).cameras])
            spreads[name] = float(np.median(np.linalg.norm(c - c.mean(axis=0), axis=1)))
        assert all(0.3 < s < 10.0 for s in spreads.values()), spreads

    def test_options_checked_before_reading(self, tmp_path: Path) -> None:
        with pytest.raises(CalibrationError, match=r"^x\.toml: up: unknown up axis"):
            load_calibration(tmp_path / "x.toml", up="up")
