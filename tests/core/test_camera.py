"""core/camera.py: projection, distortion, undistortion and Plücker lines."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from drapecap.core.camera import Camera, CameraModelError, look_at


def make_camera(dist=(), fisheye=False, size=(640, 480)) -> Camera:
    R, t = look_at([2.0, -3.0, 1.5], [0.0, 0.0, 1.0])
    K = [[650.0, 0.0, 318.3], [0.0, 655.0, 241.9], [0.0, 0.0, 1.0]]
    return Camera("cam", K, np.array(dist, float), R, t, size, fisheye=fisheye)


def points_in_view(cam: Camera, n: int = 200, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    w, h = cam.size
    uv = rng.uniform([0, 0], [w - 1, h - 1], (n, 2))
    c, d = cam.pixel_rays(uv, undistort=False)
    return c + d * rng.uniform(1.0, 8.0, (n, 1))


class TestProject:
    def test_pinned_numbers(self):
        cam = Camera("c", [[100, 0, 50], [0, 200, 40], [0, 0, 1]], [], np.eye(3), [0, 0, 0], (100, 80))
        np.testing.assert_allclose(cam.project([[1.0, 2.0, 10.0]]), [[60.0, 80.0]], atol=1e-12)

    def test_pinned_radial_distortion(self):
        cam = Camera("c", [[100, 0, 50], [0, 100, 40], [0, 0, 1]], [0.1, 0, 0, 0], np.eye(3), [0, 0, 0], (100, 80))
        # normalised (0.5, 0) -> r^2 = 0.25 -> factor 1.025 -> u = 50 + 100 * 0.5125
        np.testing.assert_allclose(cam.project([[0.5, 0.0, 1.0]]), [[101.25, 40.0]], atol=1e-12)

    @pytest.mark.parametrize("dist", [(-0.05, 0.15, -1e-4, 6e-4), (-0.33, 0.09, -0.0013, 0.0031, -0.0037),
                                      (0.19, -0.25, 0.0028, -0.0052, 0.115, 0.01, -0.02, 0.03)])
    def test_matches_opencv_pinhole(self, dist):
        cam = make_camera(dist)
        X = points_in_view(cam)
        rvec, _ = cv2.Rodrigues(cam.R)
        ref, _ = cv2.projectPoints(X, rvec, cam.t, cam.K, np.array(dist))
        np.testing.assert_allclose(cam.project(X), ref.reshape(-1, 2), atol=1e-8)

    def test_matches_opencv_fisheye(self):
        dist = (0.05, -0.01, 0.002, -0.0005)
        cam = make_camera(dist, fisheye=True)
        X = points_in_view(cam)
        rvec, _ = cv2.Rodrigues(cam.R)
        ref, _ = cv2.fisheye.projectPoints(X.reshape(-1, 1, 3), rvec, cam.t, cam.K, np.array(dist))
        np.testing.assert_allclose(cam.project(X), ref.reshape(-1, 2), atol=1e-8)

    def test_distort_off_ignores_coefficients(self):
        a, b = make_camera((-0.3, 0.1, 0, 0)), make_camera(())
        X = points_in_view(b)
        np.testing.assert_allclose(a.project(X, distort=False), b.project(X), atol=1e-12)


class TestFisheyeWithoutCoefficients:
    def test_equidistant_even_with_zero_coefficients(self):
        cam = Camera("f", [[100, 0, 50], [0, 100, 50], [0, 0, 1]], np.zeros(4), np.eye(3), [0, 0, 0], (100, 100),
                     fisheye=True)
        assert cam.has_distortion
        uv = cam.project([[1.0, 0.0, 1.0]])  # 45 deg off axis: r = f * theta
        np.testing.assert_allclose(uv, [[50 + 100 * np.pi / 4, 50]], atol=1e-9)
        ref, _ = cv2.fisheye.projectPoints(np.array([[[1.0, 0.0, 1.0]]]), np.zeros(3), np.zeros(3), cam.K,
                                           np.zeros(4))
        np.testing.assert_allclose(uv, ref.reshape(1, 2), atol=1e-9)
        np.testing.assert_allclose(cam.undistort_pixels(uv), [[150.0, 50.0]], atol=1e-6)


class TestResized:
    def test_pinned_numbers(self):
        cam = Camera("c", [[100, 0, 49.5], [0, 200, 39.5], [0, 0, 1]], [], np.eye(3), [0, 0, 0], (100, 80))
        half = cam.resized((50, 40))
        np.testing.assert_allclose(half.K, [[50, 0, 24.5], [0, 100, 19.5], [0, 0, 1]], atol=1e-12)
        assert half.size == (50, 40)

    def test_matches_an_area_downscaled_image(self):
        cam = make_camera(dist=(-0.2, 0.05, 0.001, -0.001))
        X = points_in_view(cam, 50)
        half = cam.resized((320, 240))
        # a pixel centre u of the full image is at 0.5 (u + 0.5) - 0.5 in the half-size one (cv2.INTER_AREA)
        np.testing.assert_allclose(half.project(X), 0.5 * (cam.project(X) + 0.5) - 0.5, atol=1e-9)
        img = np.zeros((480, 640), np.uint8)
        img[100:104, 200:204] = 255  # a 4x4 block: its centre (201.5, 101.5)
        small = cv2.resize(img, (320, 240), interpolation=cv2.INTER_AREA)
        v, u = np.nonzero(small == 255)
        np.testing.assert_allclose([u.mean(), v.mean()], 0.5 * (np.array([201.5, 101.5]) + 0.5) - 0.5)


class TestUndistort:
    @pytest.mark.parametrize("dist,fisheye", [((-0.05, 0.15, -1e-4, 6e-4), False),
                                              ((-0.338, 0.0967, -0.00135, 0.00316, -0.00375), False),
                                              ((-0.418, 0.507, 0, 0, -0.578), False),
                                              ((0.05, -0.01, 0.002, -0.0005), True)])
    def test_round_trip_over_image(self, dist, fisheye):
        cam = make_camera(dist, fisheye=fisheye)
        w, h = cam.size
        u, v = np.meshgrid(np.linspace(0, w - 1, 33), np.linspace(0, h - 1, 25))
        ideal = np.stack([u.ravel(), v.ravel()], axis=1)
        back = cam.undistort_pixels(cam.distort_pixels(ideal))
        assert np.abs(back - ideal).max() < 0.01

    def test_identity_without_distortion(self):
        cam = make_camera(())
        uv = np.array([[10.0, 20.0], [600.0, 400.0]])
        np.testing.assert_array_equal(cam.undistort_pixels(uv), uv)


class TestPixelPlucker:
    @pytest.mark.parametrize("dist", [(), (-0.2, 0.05, 0.001, -0.002, 0.01)])
    def test_lines_pass_through_centre_and_point(self, dist):
        cam = make_camera(dist)
        X = points_in_view(cam)
        uv = cam.project(X)
        n, m = cam.pixel_plucker(uv)
        np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-12)
        assert np.abs(np.cross(np.broadcast_to(cam.center, n.shape), n) - m).max() < 1e-9
        scale = np.linalg.norm(X, axis=1, keepdims=True)
        assert (np.abs(np.cross(X, n) - m) / scale).max() < 1e-9
        assert np.all(np.einsum("ij,ij->i", X - cam.center, n) > 0)  # pointing into the scene

    def test_moment_pinned(self):
        cam = Camera("c", [[100, 0, 50], [0, 100, 50], [0, 0, 1]], [], np.eye(3), [-1.0, 0.0, 0.0], (101, 101))
        n, m = cam.pixel_plucker([[50.0, 50.0]])  # centre (1, 0, 0) looking along +z
        np.testing.assert_allclose(n, [[0, 0, 1]], atol=1e-15)
        np.testing.assert_allclose(m, [[0, -1, 0]], atol=1e-15)


class TestLookAt:
    def test_convention(self):
        R, t = look_at([0.0, -5.0, 1.0], [0.0, 0.0, 1.0])
        cam = Camera("c", [[100, 0, 50], [0, 100, 50], [0, 0, 1]], [], R, t, (101, 101))
        np.testing.assert_allclose(cam.center, [0, -5, 1], atol=1e-12)
        np.testing.assert_allclose(cam.optical_axis, [0, 1, 0], atol=1e-12)
        # world +Z (up) appears upwards in the image (smaller v); world +X to the right
        above, right = cam.project([[0, 0, 2.0], [1.0, 0, 1.0]])
        assert above[1] < 50 and right[0] > 50


class TestValidation:
    @pytest.mark.parametrize("kwargs,field", [
        ({"K": np.eye(2)}, "K"), ({"R": np.diag([1, 1, -1.0])}, "R"), ({"t": [0, 0]}, "t"),
        ({"dist": [0.1, 0.2, 0.3]}, "dist"), ({"size": (0, 10)}, "size"), ({"K": [[np.nan] * 3] * 3}, "K"),
    ])
    def test_bad_fields_are_named(self, kwargs, field):
        base = dict(name="camX", K=np.eye(3), dist=[], R=np.eye(3), t=[0, 0, 0], size=(10, 10))
        base.update(kwargs)
        with pytest.raises(CameraModelError, match=rf"camera 'camX': {field}"):
            Camera(**base)

    def test_six_coefficients_padded_to_eight(self):
        cam = Camera("c", np.eye(3), [0.1, 0, 0, 0, 0.2, 0.3], np.eye(3), [0, 0, 0], (10, 10))
        assert cam.dist.shape == (8,) and cam.dist[5] == 0.3 and cam.dist[7] == 0.0


FIXTURES = ["pose2sim_Calib_scene.toml", "qualisys_pose2sim_demo.qca.txt", "anipose_7cam_calibration.toml",
            "freemocap_test_camera_calibration.toml", "caliscope_camera_array.toml", "easymocap_intri.yml",
            "easymocap_anerf/extri.yml", "opencv_sample_out_camera_data.yml"]


class TestRealDistortionModels:
    """Every real calibration's distortion: undistort(distort(p)) == p over the whole image."""

    @pytest.mark.parametrize("name", FIXTURES)
    def test_round_trip_over_image(self, shared_data, name):
        from drapecap.core.calibration import load_calibration

        rig = load_calibration(shared_data / "calibration" / name)
        worst = 0.0
        for cam in rig.cameras:
            w, h = cam.size
            u, v = np.meshgrid(np.linspace(0, w - 1, 41), np.linspace(0, h - 1, 31))
            ideal = np.stack([u.ravel(), v.ravel()], axis=1)
            distorted = cam.distort_pixels(ideal)
            worst = max(worst, np.abs(cam.undistort_pixels(distorted) - ideal).max())
        assert worst < 0.01, f"{name}: worst round-trip error {worst:.2e} px"

    @pytest.mark.parametrize("name", FIXTURES)
    def test_distorted_pixels_map_back_or_are_marked_unreachable(self, shared_data, name):
        """distort(undistort(p)) == p; pixels beyond a barrel model's fold are NaN, never garbage."""
        from drapecap.core.calibration import load_calibration

        for cam in load_calibration(shared_data / "calibration" / name).cameras:
            w, h = cam.size
            u, v = np.meshgrid(np.linspace(0, w - 1, 41), np.linspace(0, h - 1, 31))
            pix = np.stack([u.ravel(), v.ravel()], axis=1)
            ideal = cam.undistort_pixels(pix)
            ok = np.all(np.isfinite(ideal), axis=1)
            assert np.abs(cam.distort_pixels(ideal[ok]) - pix[ok]).max() < 0.01
            # A pixel is unreachable only if it lies beyond the largest radius the model produces.
            r_d = np.linalg.norm(cam.pixel_to_normalized(pix, undistort=False), axis=1)
            r = np.linspace(0, 3, 30001)
            reach = np.linalg.norm(cam.distort_normalized(np.stack([r, 0 * r], axis=1)), axis=1)
            k1_k2_only = not cam.dist[2:].any()  # a radially symmetric model: its reach is one radius
            fold = reach[: np.argmax(np.diff(reach) <= 0) or None].max() if k1_k2_only else np.inf
            assert np.all(ok | (r_d > fold * 0.999)), f"{cam.name}: NaN inside the model's reach"

    @pytest.mark.parametrize("name", FIXTURES)
    def test_plucker_lines_of_real_cameras(self, shared_data, name):
        from drapecap.core.calibration import load_calibration

        for cam in load_calibration(shared_data / "calibration" / name).cameras:
            X = points_in_view(cam, n=50)
            n, m = cam.pixel_plucker(cam.project(X))
            assert np.abs(np.cross(np.broadcast_to(cam.center, n.shape), n) - m).max() < 1e-9
            assert (np.abs(np.cross(X, n) - m).max(axis=1) / np.maximum(1, np.linalg.norm(X, axis=1))).max() < 1e-9
