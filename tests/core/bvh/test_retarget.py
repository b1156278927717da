"""Retargeting real CMU / Xia walks: axes, units, frame rate, and the shape of gait."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import find_peaks

from drapecap.core.angles import body_angles
from drapecap.core.bvh import BvhError, find_legs, read_bvh, retarget_legs


def world4(motion) -> dict[str, np.ndarray]:
    out = {}
    for b, R in motion.world.items():
        M = np.zeros((motion.n_frames, 4, 4))
        M[:, :3, :3], M[:, 3, 3] = R, 1.0
        out[b] = M
    out["pelvis"][:, :3, 3] = motion.pelvis_position
    return out


@pytest.fixture(scope="module")
def xia_walk(shared_data):
    return read_bvh(shared_data / "mocap" / "xia_neutral_01_000.bvh")


class TestFindLegs:
    def test_axes_cmu_and_xia(self, shared_data):
        for name in ("cmu_131_02.bvh", "xia_neutral_01_000.bvh"):
            b = read_bvh(shared_data / "mocap" / name)
            legs = find_legs(b)
            rest = b.rest_positions() @ legs.to_blender.T
            assert rest[legs.joints["thigh.L"], 0] > rest[legs.joints["thigh.R"], 0], name  # left on +X
            assert rest[legs.joints["thigh.L"], 2] > rest[legs.joints["foot.L"], 2], name  # up is +Z
            toe = b.children(legs.joints["foot.L"])[0]
            assert rest[toe, 1] < rest[legs.joints["foot.L"], 1], name  # toes forward = -Y

    def test_no_legs(self, tmp_path):
        p = tmp_path / "arm.bvh"
        p.write_text("HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Yrotation Xrotation\n"
                     "JOINT LeftArm\n{\nOFFSET 1 0 0\nCHANNELS 3 Zrotation Yrotation Xrotation\nEnd Site\n{\n"
                     "OFFSET 1 0 0\n}\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.01\n0 0 0 0 0 0\n")
        with pytest.raises(BvhError, match=r"arm.bvh: BVH has no usable legs.*thigh.L \(tried LeftUpLeg"):
            find_legs(read_bvh(p))


class TestRetargetLegs:
    def test_120_to_60_fps_takes_every_other_frame(self, xia_walk):
        full = retarget_legs(xia_walk, 0.83)
        half = retarget_legs(xia_walk, 0.83, fps=60.0)
        assert full.fps == 120.0 and half.fps == 60.0  # the file's 0.008333 s snaps to 120 fps
        assert half.n_frames == (full.n_frames - 1) // 2 + 1
        np.testing.assert_allclose(half.pelvis_position, full.pelvis_position[::2], atol=1e-12)
        for bone in ("pelvis", "shin.L", "foot.R"):
            np.testing.assert_allclose(half.world[bone], full.world[bone][::2], atol=1e-12)

    def test_resampling_interpolates_between_frames(self, xia_walk):
        full = retarget_legs(xia_walk, 0.83)
        third = full.resample(50.0)  # 120 -> 50 fps: output frame 1 is source frame 2.4
        np.testing.assert_allclose(third.pelvis_position[1], 0.6 * full.pelvis_position[2]
                                   + 0.4 * full.pelvis_position[3], atol=1e-12)

    def test_bones_keep_subject_lengths_and_segment_directions(self, xia_walk):
        m = retarget_legs(xia_walk, 0.83, fps=60.0)
        legs = find_legs(xia_walk)
        _, pos = xia_walk.forward_kinematics()
        pos = pos[::2] @ legs.to_blender.T
        d = pos[:, legs.joints["foot.L"]] - pos[:, legs.joints["shin.L"]]
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        np.testing.assert_allclose(m.world["shin.L"][:, :, 1], d[: m.n_frames], atol=2e-3)
        R = m.world["thigh.R"]
        np.testing.assert_allclose(np.swapaxes(R, 1, 2) @ R, np.broadcast_to(np.eye(3), R.shape), atol=1e-12)

    def test_xia_walk_knee_flexion_has_gait_shape(self, xia_walk):
        m = retarget_legs(xia_walk, 0.83, fps=60.0)
        a = body_angles(world4(m))
        for side in ("L", "R"):
            knee = a[f"knee_flexion_{side}"]
            swing, _ = find_peaks(knee, height=40.0, distance=30)
            assert len(swing) >= 2, side
            assert np.all((knee[swing] > 50.0) & (knee[swing] < 75.0)), (side, knee[swing])
            for p, q in zip(swing, swing[1:]):
                between, _ = find_peaks(knee[p:q], prominence=3.0)
                stance = knee[p:q][between]
                # one loading-response peak per cycle between the swing peaks: two peaks per cycle
                assert len(stance) == 1 and 5.0 < stance[0] < 30.0, (side, stance)
                assert 0.8 < (q - p) / 60.0 < 1.6  # gait cycle duration, seconds

    def test_hip_flexion_range_is_gait_like(self, xia_walk):
        a = body_angles(world4(retarget_legs(xia_walk, 0.83, fps=60.0)))
        hip = a["hip_flexion_L"]
        assert -25.0 < hip.min() < 0.0 and 20.0 < hip.max() < 50.0
