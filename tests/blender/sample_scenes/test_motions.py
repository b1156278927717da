"""Motions: the paper's four sequences, BVH retarget at 60 fps, grounding, pre-roll."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import find_peaks

from drapecap.core.angles import body_angles
from drapecap.sample_scenes.anthropometry import Anthropometry
from drapecap.sample_scenes.motions import MotionError, make_motion, sole_points, with_preroll

BODY = Anthropometry()


def angles(motion) -> dict[str, np.ndarray]:
    world = {}
    for b, R in motion.world.items():
        M = np.zeros((motion.n_frames, 4, 4))
        M[:, :3, :3], M[:, 3, 3] = R, 1.0
        world[b] = M
    world["pelvis"][:, :3, 3] = motion.pelvis_position
    return body_angles(world)


@pytest.fixture(scope="module")
def motions() -> dict:
    return {name: make_motion(name, 240, BODY) for name in ("walk", "dance", "knee_up", "knee_bend")}


class TestMakeMotion:
    def test_length_and_grounding(self, motions):
        for name, m in motions.items():
            assert m.n_frames == 240 and m.fps == 60.0, name
            np.testing.assert_allclose(sole_points(m, BODY)[:, :, 2].min(axis=1), 0.0, atol=1e-9, err_msg=name)

    def test_walk_gait(self, motions):
        a = angles(motions["walk"])
        knee = a["knee_flexion_L"]
        swing, _ = find_peaks(knee, height=40)
        assert len(swing) >= 3 and np.all((knee[swing] > 50) & (knee[swing] < 75))
        assert np.ptp(motions["walk"].pelvis_position[:, 1]) > 2.0  # it goes somewhere

    def test_dance_turns_half_around_and_crosses_legs(self, motions):
        a = angles(motions["dance"])
        turned = np.unwrap(np.radians(a["pelvis_yaw"]))
        assert np.degrees(turned[-1] - turned[0]) == pytest.approx(180.0, abs=2.0)
        assert min(a["hip_abduction_L"].min(), a["hip_abduction_R"].min()) < -15.0  # adducted across the midline

    def test_knee_up_and_knee_bend(self, motions):
        up, bend = angles(motions["knee_up"]), angles(motions["knee_bend"])
        assert up["hip_flexion_L"].max() > 90 and up["knee_flexion_R"].max() > 100
        assert bend["knee_flexion_L"].max() > 110 and bend["pelvis_z"].min() < 0.6
        j = motions["knee_bend"].joint_positions(BODY.bone_lengths(), BODY.hip_half_width)
        assert np.ptp(j["ankle.L"][:, :2], axis=0).max() < 1e-9  # the feet stay planted

    def test_bvh_walk(self, shared_data):
        m = make_motion(f"bvh:{shared_data / 'mocap' / 'xia_neutral_01_000.bvh'}", 240, BODY)
        assert m.fps == 60.0 and m.n_frames == 164  # 327 frames at 120 fps
        knee = angles(m)["knee_flexion_R"]
        swing, _ = find_peaks(knee, height=40, distance=30)
        assert len(swing) >= 2 and np.all((knee[swing] > 50) & (knee[swing] < 75))

    def test_refusals(self, tmp_path):
        with pytest.raises(MotionError, match="unknown motion 'run'"):
            make_motion("run", 10, BODY)
        with pytest.raises(MotionError, match="cannot read"):
            make_motion(f"bvh:{tmp_path / 'absent.bvh'}", 10, BODY)
        (tmp_path / "junk.bvh").write_text("not a bvh")
        with pytest.raises(MotionError, match="junk.bvh"):
            make_motion(f"bvh:{tmp_path / 'junk.bvh'}", 10, BODY)


class TestWithPreroll:
    def test_starts_at_rest_and_ends_in_the_first_pose(self, motions):
        m = motions["knee_bend"]
        p = with_preroll(m, 30, BODY)
        assert p.n_frames == 270
        for b, R in p.local_rotations().items():
            np.testing.assert_allclose(R[0], np.eye(3), atol=1e-12, err_msg=b)
            np.testing.assert_allclose(p.world[b][30:], m.world[b], atol=1e-12)
        assert sole_points(p, BODY)[0, :, 2].min() == pytest.approx(0.0, abs=1e-12)
        rest_gap = BODY.hip_joint_height - p.pelvis_position[0, 2]  # the rest mesh's soles float ~5 mm
        assert 0.0 < rest_gap < 0.01
