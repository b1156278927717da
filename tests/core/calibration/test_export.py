"""core/calibration/export.py: Pose2Sim TOML export and the import -> export -> import round trip."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from drapecap.core.calibration import CalibrationError, export_pose2sim, load_calibration
from drapecap.core.calibration.export import toml_key
from drapecap.core.camera import Camera


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    scale = max(float(np.abs(a).max()), 1.0e-300)
    return float(np.abs(a - b).max()) / scale if np.abs(a).max() > 0 else float(np.abs(b).max())


class TestExportPose2sim:
    def test_round_trip_every_fixture(self, fixture_file: tuple[Path, tuple[str, int, str]], tmp_path: Path) -> None:
        path, _ = fixture_file
        first = load_calibration(path)
        out = tmp_path / "Calib.toml"
        export_pose2sim(first.cameras, out)
        again = load_calibration(out)
        assert again.format == "pose2sim" and again.units == "m" and again.names == first.names
        for a, b in zip(first.cameras, again.cameras, strict=True):
            gaps = (_rel(a.K, b.K), _rel(a.R, b.R), _rel(a.t, b.t))
            assert max(gaps) <= 1e-9, f"{a.name}: K, R, t relative gaps {gaps}"
            np.testing.assert_array_equal(a.dist, b.dist)
            assert (a.size, a.fisheye) == (b.size, b.fisheye)

    def test_full_precision_repr(self, tmp_path: Path) -> None:
        K = np.array([[1000.0 + 1e-10, 0.0, 319.5], [0.0, 1000.1, 239.5], [0.0, 0.0, 1.0]])
        cam = Camera("c", K, [0.1, 0.2, 0.0, 0.0], np.eye(3), [0.1, 0.2, 1 / 3], (640, 480))
        export_pose2sim([cam], tmp_path / "c.toml")
        doc = tomllib.loads((tmp_path / "c.toml").read_text())
        assert doc["c"]["matrix"][0][0] == 1000.0 + 1e-10 and doc["c"]["translation"][2] == 1 / 3
        assert doc["metadata"] == {"adjusted": False, "error": 0.0}

    def test_odd_names_and_fisheye(self, tmp_path: Path) -> None:
        K = np.diag([300.0, 300.0, 1.0])
        cams = [Camera('cam "A" 1', K, [0.1, 0.0, 0.0, 0.0], np.eye(3), [0, 0, 1], (800, 600), fisheye=True),
                Camera("2", K, [], np.eye(3), [0, 0, 2], (800, 600))]
        export_pose2sim(cams, tmp_path / "c.toml")
        rig = load_calibration(tmp_path / "c.toml")
        assert rig.names == ['cam "A" 1', "2"]
        assert rig.cameras[0].fisheye is True and rig.cameras[1].dist.size == 0

    def test_reserved_and_duplicate_names(self, tmp_path: Path) -> None:
        K = np.diag([300.0, 300.0, 1.0])
        with pytest.raises(CalibrationError, match=r"out\.toml: camera 'metadata'"):
            export_pose2sim([Camera("metadata", K, [], np.eye(3), [0, 0, 1], (8, 6))], tmp_path / "out.toml")
        with pytest.raises(CalibrationError, match=r"out\.toml: camera 'a': the name is used by more than one"):
            export_pose2sim([Camera("a", K, [], np.eye(3), [0, 0, 1], (8, 6))] * 2, tmp_path / "out.toml")


class TestTomlKey:
    def test_bare_and_quoted(self) -> None:
        assert toml_key("int_cam01_img") == "int_cam01_img"
        assert toml_key("cam 1") == '"cam 1"'
        assert tomllib.loads(f'[{toml_key("a.b")}]\nx = 1\n') == {"a.b": {"x": 1}}
