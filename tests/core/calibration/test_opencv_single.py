"""core/calibration/opencv_single.py: single-camera OpenCV FileStorage (YAML and JSON)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from drapecap.core.calibration import load_calibration

K = [[6.5746697810243404e+002, 0.0, 3.1950000000000000e+002], [0.0, 6.5746697810243404e+002, 2.3950000000000000e+002],
     [0.0, 0.0, 1.0]]


class TestReadOpencv:
    def test_sample_output_pinned(self, calib_dir: Path) -> None:
        rig = load_calibration(calib_dir / "opencv_sample_out_camera_data.yml")
        assert rig.format == "opencv" and len(rig.cameras) == 1
        cam = rig.cameras[0]
        np.testing.assert_array_equal(cam.K, K)
        np.testing.assert_array_equal(cam.dist, [-4.1802327018241026e-001, 5.0715243805833121e-001, 0.0, 0.0,
                                                 -5.7843596847939704e-001])
        assert cam.size == (640, 480)
        np.testing.assert_array_equal(cam.R, np.eye(3))
        np.testing.assert_array_equal(cam.t, np.zeros(3))
        assert rig.units == "m" and "no extrinsics" in rig.units_reason

    def test_json_lowercase_keys(self, tmp_path: Path) -> None:
        f = tmp_path / "cam.json"
        fs = cv2.FileStorage(str(f), cv2.FILE_STORAGE_WRITE)
        fs.write("camera_matrix", np.array(K))
        fs.write("distortion_coefficients", np.array([[0.1, 0.01, 0.0, 0.0]]))
        fs.write("image_width", 640)
        fs.write("image_height", 480)
        fs.release()
        rig = load_calibration(f)
        assert rig.format == "opencv" and rig.names == ["cam"]
        np.testing.assert_array_equal(rig.cameras[0].K, K)
        np.testing.assert_array_equal(rig.cameras[0].dist, [0.1, 0.01, 0.0, 0.0])
