"""Fixtures for the calibration tests: the real calibration files in ../shared/data."""

from __future__ import annotations

from pathlib import Path

import pytest

# file (relative to shared/data) -> (format, number of cameras, unit of the file)
FIXTURES: dict[str, tuple[str, int, str]] = {
    "calibration/pose2sim_Calib_scene.toml": ("pose2sim", 4, "m"),
    "calibration/qualisys_pose2sim_demo.qca.txt": ("qualisys", 4, "mm"),
    "calibration/anipose_7cam_calibration.toml": ("anipose", 7, "mm"),
    "calibration/freemocap_test_camera_calibration.toml": ("freemocap", 3, "mm"),
    "calibration/caliscope_camera_array.toml": ("caliscope", 4, "m"),
    "calibration/easymocap_intri.yml": ("easymocap", 8, "m"),
    "calibration/easymocap_anerf/intri.yml": ("easymocap", 6, "m"),
    "calibration/easymocap_anerf/extri.yml": ("easymocap", 6, "m"),
    "calibration/opencv_sample_out_camera_data.yml": ("opencv", 1, "m"),
    "real/caliscope_charuco_4cam/camera_array.toml": ("caliscope", 4, "m"),
    "real/pose2sim_demo_singleperson/calibration/Calib.qca.txt": ("qualisys", 4, "mm"),
}


@pytest.fixture(scope="session")
def calib_dir(shared_data: Path) -> Path:
    """shared/data/calibration."""
    return shared_data / "calibration"


@pytest.fixture(params=sorted(FIXTURES), ids=lambda p: Path(p).name)
def fixture_file(request: pytest.FixtureRequest, shared_data: Path) -> tuple[Path, tuple[str, int, str]]:
    """(path, (format, camera count, file unit)) for every real calibration file."""
    path = shared_data / request.param
    if not path.is_file():
        pytest.skip(f"{path} missing")
    return path, FIXTURES[request.param]
