"""The camera ring: the paper's layout, plausible intrinsics, the subject kept in view."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.sample_scenes.anthropometry import Anthropometry
from drapecap.sample_scenes.meshes import body_mesh
from drapecap.sample_scenes.motions import make_motion
from drapecap.sample_scenes.rig import fit_ring, ring_cameras, subject_points


class TestRingCameras:
    # layout, heights (m), fx range (px at 640), k1 range, azimuth gaps (deg)
    @pytest.mark.parametrize("layout, heights, fx, k1, gaps", [
        ("ring", (1.0, 1.5), (600, 700), (-0.1, -0.05), [90.0, 90.0, 90.0]),
        ("high", (2.2, 2.6), (540, 700), (-0.2, -0.12), [85.0, 90.0, 75.0]),
        ("low", (0.5, 0.95), (450, 520), (-0.26, -0.2), [70.0, 100.0, 90.0]),
    ])
    def test_layout_and_intrinsics(self, layout, heights, fx, k1, gaps):
        target = np.array([0.0, 0.0, 0.55])
        cams = ring_cameras(3.5, (640, 480), target, distortion=True, layout=layout)
        assert [c.name for c in cams] == ["cam_01", "cam_02", "cam_03", "cam_04"]
        for c in cams:
            assert np.linalg.norm(c.center[:2]) == pytest.approx(3.5)
            assert heights[0] <= c.center[2] <= heights[1]
            to_target = (target - c.center) / np.linalg.norm(target - c.center)
            assert c.optical_axis @ to_target == pytest.approx(1.0)
            assert fx[0] <= c.K[0, 0] <= fx[1] and c.K[0, 0] == c.K[1, 1]
            assert 0 < abs(c.K[0, 2] - 319.5) < 10 and k1[0] <= c.dist[0] <= k1[1] and c.dist.shape == (5,)
        azimuths = sorted(np.degrees(np.arctan2(c.center[1], c.center[0])) % 360 for c in cams)
        np.testing.assert_allclose(np.diff(azimuths), gaps)

    def test_high_cameras_look_down_through_unequal_lenses(self):
        target = np.array([0.0, 0.0, 0.55])
        cams = ring_cameras(4.0, (640, 480), target, layout="high")
        assert all((target - c.center)[2] / np.linalg.norm(target - c.center) < -0.35 for c in cams)  # > 20 deg
        assert len({round(c.K[0, 0]) for c in cams}) == 4

    def test_low_cameras_see_under_the_hem_through_decentred_lenses(self):
        target = np.array([0.0, 0.0, 0.55])
        cams = ring_cameras(4.0, (640, 480), target, distortion=True, layout="low")
        # no higher than a 1.68 m subject's hip joints (0.91 m): they look level or up at the hem
        assert max(c.center[2] for c in cams) <= 0.9 and all(c.optical_axis[2] > -0.1 for c in cams)
        assert all(c.dist[2] != 0 and c.dist[3] != 0 and c.dist[4] == 0 for c in cams)
        ring = ring_cameras(4.0, (640, 480), target, distortion=True)
        assert all(c.dist[2] == c.dist[3] == 0 for c in ring)

    def test_unknown_layout_named(self):
        with pytest.raises(ValueError, match="'square'.*ring, high, low"):
            ring_cameras(4.0, (640, 480), np.zeros(3), layout="square")

    def test_scales_with_size(self):
        small = ring_cameras(3.5, (160, 120), np.zeros(3))[0]
        big = ring_cameras(3.5, (640, 480), np.zeros(3))[0]
        assert small.K[0, 0] * 4 == pytest.approx(big.K[0, 0]) and small.dist.size == 0


def walk_points(body: Anthropometry) -> np.ndarray:
    """(F, N, 3) body mesh vertices carried by their bones through a 240-frame walk."""
    motion = make_motion("walk", 240, body)
    mesh = body_mesh(body)
    names = sorted(mesh.groups)
    bones = list(np.asarray(names)[np.stack([mesh.groups[n] for n in names], 1).argmax(1)])
    return subject_points(motion, body, mesh.vertices, bones)


class TestFitRing:
    @pytest.mark.parametrize("layout, largest", [("ring", 6.0), ("high", 7.0), ("low", 7.0)])
    def test_walk_stays_in_view(self, layout: str, largest: float):
        pts = walk_points(Anthropometry())
        radius, target = fit_ring(pts, (640, 480), 0.56, layout=layout)
        assert 3.0 <= radius <= largest
        for cam in ring_cameras(radius, (640, 480), target, center_xy=target[:2], layout=layout):
            uv = cam.project(pts.reshape(-1, 3))
            assert uv.min() > 0 and uv[:, 0].max() < 640 and uv[:, 1].max() < 480

    def test_subject_points_follow_bones(self):
        body = Anthropometry()
        motion = make_motion("knee_bend", 60, body)
        foot_tip = np.array([[body.hip_half_width, -body.foot_forward, body.ankle_height]])
        pts = subject_points(motion, body, foot_tip, ["foot.L"])
        j = motion.joint_positions(body.bone_lengths(), body.hip_half_width)
        np.testing.assert_allclose(pts[:, 0], j["toe.L"], atol=1e-12)
