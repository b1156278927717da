"""core/calibration/units.py: unit detection, override and conversion."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from drapecap.core.calibration import CalibrationError, load_calibration
from drapecap.core.calibration.units import CM_ABOVE, MM_ABOVE, rig_scale, unit_from_scale
from drapecap.core.camera import Camera


def _cam(name: str, centre: list[float]) -> Camera:
    R = np.eye(3)
    return Camera(name, np.diag([500.0, 500.0, 1.0]), np.zeros(0), R, -R @ np.array(centre), (640, 480))


class TestAutoUnits:
    def test_every_fixture(self, fixture_file: tuple[Path, tuple[str, int, str]]) -> None:
        path, (_, _, unit) = fixture_file
        rig = load_calibration(path)
        assert rig.units == unit, rig.units_reason
        assert rig.units_reason.startswith("auto")

    def test_qualisys_reported_as_mm(self, calib_dir: Path) -> None:
        rig = load_calibration(calib_dir / "qualisys_pose2sim_demo.qca.txt")
        assert rig.units == "mm" and "Qualisys" in rig.units_reason


class TestUnitsOverride:
    @pytest.mark.parametrize("unit, factor", [("m", 1.0), ("cm", 0.01), ("mm", 0.001)])
    def test_override_scales_t(self, calib_dir: Path, unit: str, factor: float) -> None:
        rig = load_calibration(calib_dir / "anipose_7cam_calibration.toml", units=unit)
        assert rig.units == unit and rig.units_reason == f"explicit units={unit!r}"
        np.testing.assert_allclose(rig.cameras[1].t, np.array([117.3672986155046, 262.4968784063239,
                                                               1478.8177605708502]) * factor, rtol=1e-15)

    def test_override_of_qualisys_says_so(self, calib_dir: Path) -> None:
        rig = load_calibration(calib_dir / "qualisys_pose2sim_demo.qca.txt", units="m")
        assert rig.units == "m" and "overriding" in rig.units_reason
        np.testing.assert_allclose(rig.cameras[0].center, [1460.2323709212087, -1909.1590482454608,
                                                           1896.5058524092062], rtol=1e-14)

    def test_bad_option(self, calib_dir: Path) -> None:
        with pytest.raises(CalibrationError, match=r"anipose_7cam_calibration\.toml: units: unknown units 'feet'"):
            load_calibration(calib_dir / "anipose_7cam_calibration.toml", units="feet")


class TestRigScale:
    def test_median_distance_from_centroid(self) -> None:
        cams = [_cam("a", [2, 0, 0]), _cam("b", [-2, 0, 0]), _cam("c", [0, 4, 0]), _cam("d", [0, -4, 0])]
        scale, what = rig_scale(cams)  # type: ignore[misc]
        assert scale == pytest.approx(3.0, abs=1e-15) and "centroid" in what

    def test_single_camera_uses_t(self) -> None:
        scale, what = rig_scale([_cam("a", [0, 3, 4])])  # type: ignore[misc]
        assert scale == pytest.approx(5.0, abs=1e-15) and "origin" in what

    def test_no_extrinsics(self) -> None:
        assert rig_scale([_cam("a", [0, 0, 0]), _cam("b", [0, 0, 0])]) is None


class TestUnitFromScale:
    def test_thresholds(self) -> None:
        assert [unit_from_scale(s) for s in (0.5, 10.0, CM_ABOVE - 1e-9, CM_ABOVE, 250.0, MM_ABOVE, 5000.0)] == \
            ["m", "m", "m", "cm", "cm", "mm", "mm"]

    def test_studio_rigs_in_each_unit(self) -> None:
        for radius_m in (0.5, 1.0, 3.0, 10.0):
            assert unit_from_scale(radius_m) == "m"
            assert unit_from_scale(radius_m * 1000) == "mm"
        for radius_m in (1.0, 3.0):
            assert unit_from_scale(radius_m * 100) == "cm"
