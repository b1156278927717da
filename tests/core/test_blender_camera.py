"""core/blender_camera.py: OpenCV <-> Blender camera parameters (the half-pixel and axis conventions)."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.blender_camera import (blender_normalized_to_pixels, blender_params,
                                          camera_from_blender_params)
from drapecap.core.camera import Camera, CameraModelError, look_at


def cam(w=640, h=480, fx=600.0, fy=600.0, cx=None, cy=None) -> Camera:
    cx = w / 2 - 0.5 if cx is None else cx
    cy = h / 2 - 0.5 if cy is None else cy
    R, t = look_at([1.0, -4.0, 1.2], [0.0, 0.0, 1.0])
    return Camera("c", [[fx, 0, cx], [0, fy, cy], [0, 0, 1]], [], R, t, (w, h))


class TestBlenderParams:
    def test_centred_principal_point_has_no_shift(self):
        # OpenCV's image centre is (w/2 - 0.5, h/2 - 0.5) because pixel centres sit on integers.
        p = blender_params(cam())
        assert p.shift_x == pytest.approx(0.0, abs=1e-15) and p.shift_y == pytest.approx(0.0, abs=1e-15)

    def test_pinned_landscape(self):
        p = blender_params(cam(fx=640.0, fy=640.0, cx=330.0, cy=230.0))
        assert p.sensor_fit == "HORIZONTAL" and p.resolution == (640, 480)
        assert p.lens == pytest.approx(36.0)  # fx == w: 36 mm sensor -> 36 mm lens
        assert p.shift_x == pytest.approx((320 - 330.5) / 640)
        assert p.shift_y == pytest.approx((230.5 - 240) / 640)
        assert p.sensor_height == pytest.approx(27.0)

    def test_portrait_uses_vertical_fit(self):
        p = blender_params(cam(w=1088, h=1920, fx=1671.5, fy=1671.5))
        assert p.sensor_fit == "VERTICAL"
        assert p.lens == pytest.approx(1671.5 * 36 / 1920)

    def test_non_square_pixels_become_pixel_aspect(self):
        p = blender_params(cam(fx=660.0, fy=600.0))
        assert p.pixel_aspect_x == 1.0 and p.pixel_aspect_y == pytest.approx(1.1)
        q = blender_params(cam(fx=600.0, fy=660.0))
        assert q.pixel_aspect_x == pytest.approx(1.1) and q.pixel_aspect_y == 1.0

    def test_axis_flip(self):
        c = cam()
        M = blender_params(c).matrix_world
        np.testing.assert_allclose(-M[:3, 2], c.optical_axis, atol=1e-12)  # Blender looks down -Z
        np.testing.assert_allclose(-M[:3, 1], c.R[1], atol=1e-12)  # Blender +Y up = OpenCV -y
        np.testing.assert_allclose(M[:3, 3], c.center, atol=1e-12)

    def test_skew_is_refused(self):
        c = cam()
        c.K[0, 1] = 2.0
        with pytest.raises(CameraModelError, match="skew"):
            blender_params(c)


class TestCameraFromBlenderParams:
    @pytest.mark.parametrize("args", [dict(), dict(w=1088, h=1920, fx=1671.5, fy=1671.4, cx=564.6, cy=933.0),
                                      dict(fx=650, fy=640, cx=300.7, cy=250.2), dict(fx=640, fy=655)])
    def test_round_trip(self, args):
        c = cam(**args)
        back = camera_from_blender_params(blender_params(c), "c")
        np.testing.assert_allclose(back.K, c.K, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(back.R, c.R, atol=1e-12)
        np.testing.assert_allclose(back.t, c.t, atol=1e-12)


class TestBlenderNormalizedToPixels:
    def test_half_pixel(self):
        # Blender's frame corner (0, 1) is the outer corner of OpenCV's pixel (0, 0), centred on (0, 0).
        uv = blender_normalized_to_pixels([[0.0, 1.0], [1.0, 0.0], [0.5, 0.5]], (640, 480))
        np.testing.assert_allclose(uv, [[-0.5, -0.5], [639.5, 479.5], [319.5, 239.5]])
