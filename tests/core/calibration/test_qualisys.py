"""core/calibration/qualisys.py: Qualisys .qca.txt, and its agreement with the Pose2Sim TOML."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from drapecap.core.calibration import load_calibration

# camera cam01 of qualisys_pose2sim_demo.qca.txt, copied from the file
M1 = np.array([[0.5536380477336265, 0.8046719867383512, 0.2144479094331626],
               [-0.4345300743838753, 0.05946489349975602, 0.8986921279821063],
               [0.7104002579937896, -0.5907342212870501, 0.3825762057979294]])
POS1_MM = np.array([1460.2323709212087, -1909.1590482454608, 1896.5058524092062])


class TestReadQualisys:
    def test_cam01_pinned(self, calib_dir: Path) -> None:
        rig = load_calibration(calib_dir / "qualisys_pose2sim_demo.qca.txt")
        assert rig.format == "qualisys" and rig.names == ["cam01", "cam02", "cam03", "cam04"]
        cam = rig.cameras[0]
        np.testing.assert_allclose(cam.center, POS1_MM / 1000, rtol=1e-14)
        # convention: camera x axis = first row of M, viewing direction = minus its third row
        np.testing.assert_array_equal(cam.R[0], M1[0])
        np.testing.assert_array_equal(cam.optical_axis, -M1[2])
        np.testing.assert_array_equal(cam.R[1], -M1[1])
        assert cam.K[0, 0] == 107599.671875 / 64 and cam.K[1, 1] == 107588.828125 / 64
        assert cam.K[0, 2] == 34110.316406 / 64 - 0 and cam.K[1, 2] == 60680.792969 / 64
        np.testing.assert_array_equal(cam.dist, [-0.046183, 0.139983, 0.000608, 0.00069, 0.0])
        assert cam.size == (1088, 1920)
        assert cam.extra["error"] == 0.402

    def test_principal_point_relative_to_fov_video(self, tmp_path: Path, calib_dir: Path) -> None:
        text = (calib_dir / "qualisys_pose2sim_demo.qca.txt").read_text()
        first = '<fov_video bottom="1919" left="0" right="1087" top="0"/>'
        f = tmp_path / "crop.qca.txt"
        f.write_text(text.replace(first, '<fov_video bottom="1819" left="40" right="1047" top="100"/>', 1))
        cam = load_calibration(f).cameras[0]
        assert cam.size == (1008, 1720)
        assert cam.K[0, 2] == 34110.316406 / 64 - 40 and cam.K[1, 2] == 60680.792969 / 64 - 100


class TestQualisysAgreesWithPose2sim:
    def test_same_rig_two_ways(self, calib_dir: Path) -> None:
        q = load_calibration(calib_dir / "qualisys_pose2sim_demo.qca.txt")
        p = load_calibration(calib_dir / "pose2sim_Calib_scene.toml")
        assert (q.units, p.units) == ("mm", "m")
        centre = max(float(np.linalg.norm(a.center - b.center)) for a, b in zip(q.cameras, p.cameras, strict=True))
        axis = max(float(np.degrees(np.arccos(np.clip(a.optical_axis @ b.optical_axis, -1, 1))))
                   for a, b in zip(q.cameras, p.cameras))
        focal = max(float(np.max(np.abs(np.diag(a.K)[:2] / np.diag(b.K)[:2] - 1))) for a, b in zip(q.cameras, p.cameras))
        msg = f"max centre gap {centre:.4f} m, max axis angle {axis:.3f} deg, max focal gap {100 * focal:.3f} %"
        assert centre < 0.2, msg
        assert axis < 3.0, msg
        assert focal < 0.015, msg
        assert all(a.size == b.size for a, b in zip(q.cameras, p.cameras)), msg
