"""Motion: world <-> rest-relative rotations, resampling, joint positions."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.angles import BONES, joint_rotation, knee_angles, pelvis_rotation, rest_frames
from drapecap.core.angles.motion import PARENTS, Motion


def bent_knee_motion(n: int = 3) -> Motion:
    flex = np.linspace(0.0, 60.0, n)
    local = {"shin.L": joint_rotation("knee", "L", {"flexion": flex}),
             "pelvis": rest_frames()["pelvis"].T @ pelvis_rotation(np.linspace(0, 90, n), 0.0, 0.0)}
    return Motion.from_local(60.0, np.tile([0.0, 0.0, 0.9], (n, 1)), local)


class TestFromLocal:
    def test_forward_kinematics_gives_the_knee_angle(self):
        m = bent_knee_motion()
        np.testing.assert_allclose(knee_angles(m.world["thigh.L"], m.world["shin.L"], "L")["flexion"],
                                   [0.0, 30.0, 60.0], atol=1e-12)

    def test_parents_listed_before_children(self):
        order = list(BONES)
        assert all(PARENTS[b] is None or order.index(PARENTS[b]) < order.index(b) for b in BONES)


class TestLocalRotations:
    def test_round_trip(self):
        m = bent_knee_motion()
        back = Motion.from_local(m.fps, m.pelvis_position, m.local_rotations())
        for b in BONES:
            np.testing.assert_allclose(back.world[b], m.world[b], atol=1e-12)

    def test_rest_is_identity(self):
        m = Motion.from_local(60.0, np.zeros((1, 3)), {})
        for b, R in m.local_rotations().items():
            np.testing.assert_allclose(R[0], np.eye(3), atol=1e-15, err_msg=b)


class TestResample:
    def test_halfway_slerp(self):
        # knee 0 -> 60 deg in one frame at 60 fps, thigh still (world slerps of both bones)
        m = Motion.from_local(60.0, np.zeros((2, 3)), {"shin.L": joint_rotation("knee", "L", {"flexion": [0, 60.0]})})
        r = m.resample(120.0)
        assert r.n_frames == 3
        assert knee_angles(r.world["thigh.L"], r.world["shin.L"], "L")["flexion"][1] == pytest.approx(30.0)


class TestJointPositions:
    def test_rest_pose_geometry(self):
        m = Motion.from_local(60.0, [[0.0, 0.0, 0.9]], {})
        lengths = {f"{b}.{s}": v for s in "LR" for b, v in (("thigh", 0.4), ("shin", 0.4), ("foot", 0.1))}
        j = m.joint_positions(lengths, 0.1)
        np.testing.assert_allclose(j["hip.L"][0], [0.1, 0, 0.9])
        np.testing.assert_allclose(j["ankle.R"][0], [-0.1, 0, 0.1], atol=1e-15)
        np.testing.assert_allclose(j["toe.L"][0], [0.1, -0.1, 0.1], atol=1e-15)
