"""core/overlay/lens.py: overscan render + remap reproduces Camera.project's distortion."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.overlay.lens import distort_render, distortion_maps, overscan_camera, pixel_grid
from drapecap.sample_scenes import distortion as generator_distortion

from .conftest import SIZE, lift, pinhole

DIST = (-0.3, 0.06, 0.001, -0.002)


class TestPixelGrid:
    def test_row_major_pixel_centres(self):
        g = pixel_grid((3, 2))
        assert g.tolist() == [[0, 0], [1, 0], [2, 0], [0, 1], [1, 1], [2, 1]]


class TestOverscanCamera:
    def test_pinhole_needs_no_overscan(self):
        cam, pad = overscan_camera(pinhole())
        assert pad == 0 and cam.size == SIZE and not cam.has_distortion

    def test_covers_every_ideal_pixel_and_keeps_the_projection(self):
        cam = pinhole(dist=DIST)
        over, pad = overscan_camera(cam)
        assert not over.has_distortion and over.size == (SIZE[0] + 2 * pad, SIZE[1] + 2 * pad)
        ideal = cam.undistort_pixels(pixel_grid(SIZE)) + pad
        assert ideal.min() >= 0 and ideal[:, 0].max() <= over.size[0] - 1 and ideal[:, 1].max() <= over.size[1] - 1
        X = lift(np.array([[10.0, 5.0], [70.0, 60.0]]))
        np.testing.assert_allclose(over.project(X), cam.project(X, distort=False) + pad, atol=1e-9)

    def test_too_wide_a_field_of_view_is_refused(self):
        wide = pinhole(dist=(0.01, 0.0, 0.0, 0.0), fisheye=True)
        wide.K[0, 0] = wide.K[1, 1] = 42.0   # ~equidistant: the corners (64 px) are 87 deg off axis
        with pytest.raises(ValueError, match="camera 'cam_a': dist needs a .* pinhole render"):
            overscan_camera(wide)

    def test_folding_lens_is_refused(self):
        with pytest.raises(ValueError, match="camera 'cam_a': dist"):
            overscan_camera(pinhole(dist=(-2.5, 0.0, 0.0, 0.0)))


class TestDistortionMaps:
    def test_a_render_of_its_ideal_coordinates_remaps_to_the_undistorted_pixels(self):
        cam = pinhole(dist=DIST)
        over, pad = overscan_camera(cam)
        w, h = over.size
        u, v = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
        render = np.dstack([u, v])                         # each ideal pixel shows its own coordinates
        out = distort_render(render, distortion_maps(cam, pad))
        expect = cam.undistort_pixels(pixel_grid(SIZE)).reshape(SIZE[1], SIZE[0], 2) + pad
        # bilinear of a linear ramp is exact up to cv2.remap's 1/32 px interpolation table (INTER_TAB_SIZE)
        np.testing.assert_allclose(out, expect, atol=1 / 64 + 1e-4)

    def test_same_maps_as_the_take_generator(self):
        cam = pinhole(dist=DIST)
        over, pad = overscan_camera(cam)
        gen_over, gen_pad = generator_distortion.overscan_camera(cam)
        assert pad == gen_pad and over.size == gen_over.size
        for a, b in zip(distortion_maps(cam, pad), generator_distortion.distortion_maps(cam, gen_pad)):
            assert np.array_equal(a, b)


class TestDistortRender:
    def test_none_maps_return_the_image(self):
        img = np.arange(12, dtype=np.uint8).reshape(3, 4)
        assert distort_render(img, None) is img

    def test_outside_the_render_is_transparent(self):
        maps = (np.full((2, 2), -5.0, np.float32), np.zeros((2, 2), np.float32))
        assert not distort_render(np.full((4, 4, 4), 255, np.uint8), maps).any()
