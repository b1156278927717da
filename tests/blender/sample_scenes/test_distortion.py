"""Overscan render cameras, supersampling and the distortion remap agree with the camera model."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.sample_scenes.distortion import apply_distortion, distortion_maps, overscan_camera, supersampled
from drapecap.sample_scenes.rig import ring_cameras


@pytest.fixture
def cam():
    return ring_cameras(3.5, (320, 240), np.array([0.0, 0.0, 0.8]), distortion=True)[0]


class TestOverscanCamera:
    def test_covers_every_needed_ideal_pixel(self, cam):
        rcam, pad = overscan_camera(cam)
        mx, my = distortion_maps(cam, pad)
        assert pad > 0 and not rcam.has_distortion
        assert mx.min() >= 0 and my.min() >= 0
        assert mx.max() <= rcam.size[0] - 1 and my.max() <= rcam.size[1] - 1

    def test_no_distortion_is_a_copy(self, cam):
        plain = ring_cameras(3.5, (320, 240), np.zeros(3))[0]
        rcam, pad = overscan_camera(plain)
        assert pad == 0 and rcam is not plain and rcam.size == plain.size


class TestDistortionMaps:
    def test_footage_pixel_sees_the_point_the_camera_model_says(self, cam):
        rcam, pad = overscan_camera(cam)
        mx, my = distortion_maps(cam, pad)
        rng = np.random.default_rng(0)
        X = np.array([0, 0, 0.8]) + rng.uniform(-0.5, 0.5, size=(50, 3))
        uv = cam.project(X)  # distorted footage pixels
        iu, iv = np.round(uv).astype(int).T
        ok = (iu >= 0) & (iu < 320) & (iv >= 0) & (iv < 240)
        # at the integer footage pixel, the map points where the ideal camera sees that pixel's ray
        c, d = cam.pixel_rays(np.stack([iu[ok], iv[ok]], 1).astype(float))
        depth = cam.world_to_camera(X[ok])[:, 2]
        P = c + d * (depth / (d @ cam.optical_axis))[:, None]
        np.testing.assert_allclose(np.stack([mx[iv[ok], iu[ok]], my[iv[ok], iu[ok]]], 1), rcam.project(P), atol=1e-6)


class TestSupersampled:
    def test_box_filter_convention(self, cam):
        plain = ring_cameras(3.5, (320, 240), np.zeros(3))[0]
        big = supersampled(plain, 2)
        X = np.array([[0.3, -0.2, 1.0], [0.0, 0.0, 0.5]])
        np.testing.assert_allclose(big.project(X), 2 * plain.project(X) + 0.5, atol=1e-9)
        assert big.size == (640, 480)


class TestApplyDistortion:
    def test_identity_without_maps(self):
        img = np.arange(12, dtype=np.uint8).reshape(2, 2, 3)
        assert apply_distortion(img, None) is img
