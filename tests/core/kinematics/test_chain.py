"""Kinematic tree: construction, pose-vector layout, forward kinematics, increments."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.kinematics.chain import Joint, KinematicChain, KinematicsError
from drapecap.core.kinematics.twist import exp_se3, rotation_twist

from .synthetic_chain import lower_body

X, Y, Z = np.eye(3)


def leg() -> KinematicChain:
    """pelvis (root) at (0, 0, 1), hip 3 DoF at (0.1, 0, 0.9), knee hinge at z 0.5, ankle 2 DoF at z 0.1."""
    return KinematicChain([
        Joint("pelvis", None, [0, 0, 1.0]),
        Joint("thigh.L", "pelvis", [0.1, 0, 0.9], [X, Y, Z]),
        Joint("shin.L", "thigh.L", [0.1, 0, 0.5], [X], [[0.0, 2.6]]),
        Joint("foot.L", "shin.L", [0.1, 0, 0.1], [X, Z]),
    ])


def set_angles(chain: KinematicChain, values: dict[str, float], root=None) -> np.ndarray:
    x = chain.rest_pose()
    if root is not None:
        x[:6] = root
    for k, v in values.items():
        x[chain.layout.index(k)] = v
    return x


class TestJoint:
    def test_default_limits_unbounded(self):
        j = Joint("shin.L", "thigh.L", [0, 0, 0.5], [X])
        np.testing.assert_array_equal(j.limits, [[-np.inf, np.inf]])

    def test_rejects_non_unit_axis(self):
        with pytest.raises(KinematicsError, match="joint 'knee'.*unit"):
            Joint("knee", "hip", [0, 0, 0], [[0, 0, 2.0]])

    def test_rejects_bad_limits(self):
        with pytest.raises(KinematicsError, match="joint 'knee'.*lower <= upper"):
            Joint("knee", "hip", [0, 0, 0], [X], [[1.0, 0.0]])
        with pytest.raises(KinematicsError, match="joint 'knee'.*limits must be"):
            Joint("knee", "hip", [0, 0, 0], [X], [[0.0, 1.0], [0.0, 1.0]])

    def test_rejects_bad_axes_shape(self):
        with pytest.raises(KinematicsError, match=r"joint 'knee': axes must be \(k, 3\)"):
            Joint("knee", "hip", [0, 0, 0], [1.0, 0])

    def test_rejects_bad_position(self):
        with pytest.raises(KinematicsError, match="joint 'knee'.*position"):
            Joint("knee", "hip", [0, 0])


class TestKinematicChain:
    def test_layout_names(self):
        c = leg()
        assert c.layout.names == ["pelvis:wx", "pelvis:wy", "pelvis:wz", "pelvis:vx", "pelvis:vy", "pelvis:vz",
                                  "thigh.L:0", "thigh.L:1", "thigh.L:2", "shin.L:0", "foot.L:0", "foot.L:1"]
        assert c.layout.size == 12 and c.n_dofs == 6
        assert c.layout.index("shin.L:0") == 9

    def test_order_independent_of_input_order(self):
        a = leg()
        b = KinematicChain(list(reversed(a.joints)))
        assert b.names == a.names
        np.testing.assert_array_equal(b.parent_index, [-1, 0, 1, 2])

    def test_affects_ancestors(self):
        c = leg()
        np.testing.assert_array_equal(c.affects[c.joint_index("shin.L")], [1, 1, 1, 1, 0, 0])
        np.testing.assert_array_equal(c.affects[c.joint_index("pelvis")], [0] * 6)

    def test_errors_name_the_joint(self):
        j = leg().joints
        with pytest.raises(KinematicsError, match="'thigh.L' appears twice"):
            KinematicChain(j + [j[1]])
        with pytest.raises(KinematicsError, match="exactly one root"):
            KinematicChain(j + [Joint("other", None, [0, 0, 0])])
        with pytest.raises(KinematicsError, match="joint 'toe'.*parent 'nail'"):
            KinematicChain(j + [Joint("toe", "nail", [0, 0, 0])])
        with pytest.raises(KinematicsError, match="joint 'pelvis'.*root"):
            KinematicChain([Joint("pelvis", None, [0, 0, 1], [X])])
        with pytest.raises(KinematicsError, match="no joint 'shin.L '"):
            leg().joint_index("shin.L ")

    def test_pose_length_error(self):
        with pytest.raises(KinematicsError, match="expected 12 values"):
            leg().forward(np.zeros(11))
        with pytest.raises(KinematicsError, match=r"non-finite values for \['shin.L:0'\]"):
            leg().forward(set_angles(leg(), {"shin.L:0": np.nan}))


class TestForward:
    def test_rest_pose_is_identity(self):
        fk = leg().forward(leg().rest_pose())
        np.testing.assert_allclose(fk.joint_transforms, np.broadcast_to(np.eye(4), (4, 4, 4)), atol=0)
        np.testing.assert_allclose(fk.joint_positions, leg().rest_positions)

    def test_knee_flexion_90_moves_ankle_back(self):
        c = leg()
        fk = c.forward(set_angles(c, {"shin.L:0": np.pi / 2}))
        # ankle offset (0, 0, -0.4) from the knee turned +90 deg about +x -> (0, +0.4, 0)
        np.testing.assert_allclose(fk.joint_positions[3], [0.1, 0.4, 0.5], atol=1e-15)
        np.testing.assert_allclose(fk.joint_positions[2], [0.1, 0.0, 0.5], atol=1e-15)

    def test_hip_and_knee(self):
        c = leg()
        fk = c.forward(set_angles(c, {"thigh.L:0": -np.pi / 2, "shin.L:0": np.pi / 2}))
        np.testing.assert_allclose(fk.joint_positions[2], [0.1, -0.4, 0.9], atol=1e-15)  # thigh forward
        np.testing.assert_allclose(fk.joint_positions[3], [0.1, -0.4, 0.5], atol=1e-15)  # shin hangs down
        np.testing.assert_allclose(fk.axis_dirs[3], X, atol=1e-15)  # knee axis still x
        np.testing.assert_allclose(fk.axis_points[3], [0.1, -0.4, 0.9], atol=1e-15)

    def test_hip_abduction_turns_knee_axis(self):
        c = leg()
        fk = c.forward(set_angles(c, {"thigh.L:2": np.pi / 2}))  # hip rotation about z by 90
        np.testing.assert_allclose(fk.axis_dirs[3], Y, atol=1e-15)
        np.testing.assert_allclose(fk.axis_dirs[4], Y, atol=1e-15)
        np.testing.assert_allclose(fk.axis_dirs[5], Z, atol=1e-15)

    def test_root_translation_and_rotation(self):
        c = leg()
        fk = c.forward(set_angles(c, {}, root=[0, 0, 0, 1.0, 2.0, 3.0]))
        np.testing.assert_allclose(fk.joint_positions, c.rest_positions + [1, 2, 3], atol=1e-15)
        fk = c.forward(set_angles(c, {}, root=[0, 0, np.pi / 2, 0, 0, 0]))  # about the world z axis
        np.testing.assert_allclose(fk.joint_positions[1], [0.0, 0.1, 0.9], atol=1e-15)
        np.testing.assert_allclose(fk.pivot, [0, 0, 1.0], atol=1e-15)

    def test_paper_order_with_current_axes(self):
        """G_foot = exp(t_k xi'_k) ... exp(t_1 xi'_1) exp(xi_root) with the current axes (eq. 8)."""
        c = leg()
        rng = np.random.default_rng(3)
        x = np.concatenate([rng.normal(scale=0.5, size=6), rng.normal(scale=0.6, size=6)])
        fk = c.forward(x)
        M = exp_se3(x[:6])
        for d in range(c.n_dofs):
            M = exp_se3(x[6 + d] * rotation_twist(fk.axis_dirs[d], fk.axis_points[d])) @ M
        np.testing.assert_allclose(M, fk.joint_transforms[3], atol=1e-12)

    def test_product_of_exponentials_rest_axes(self):
        c = leg()
        x = set_angles(c, {"thigh.L:0": 0.3, "thigh.L:1": -0.2, "shin.L:0": 1.0}, root=[0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
        expected = exp_se3(x[:6])
        for d in range(4):  # thigh 0..2 and the knee drive the shin
            expected = expected @ exp_se3(x[6 + d] * c.rest_twists[d])
        np.testing.assert_allclose(c.forward(x).joint_transforms[2], expected, atol=1e-14)

    def test_forward_parts_matrix_or_twist(self):
        c = leg()
        xi = np.array([0.2, -0.1, 0.4, 0.3, 0.0, -0.2])
        angles = np.linspace(-0.5, 0.5, 6)
        a = c.forward_parts(exp_se3(xi), angles)
        b = c.forward_parts(xi, angles)
        np.testing.assert_allclose(a.joint_transforms, b.joint_transforms, atol=1e-12)
        with pytest.raises(KinematicsError, match="not a rigid motion"):
            c.forward_parts(2 * np.eye(4), angles)

    def test_two_legs_are_independent(self):
        c, _ = lower_body()
        fk = c.forward(set_angles(c, {"shin.L:0": 1.0}))
        np.testing.assert_allclose(fk.joint_transforms[c.joint_index("foot.R")], np.eye(4), atol=0)


class TestRetract:
    def test_root_rotation_about_pivot(self):
        c = leg()
        x0 = set_angles(c, {}, root=[0, 0, 0.3, 1.0, 0, 0])
        x1 = c.retract(x0, np.r_[0, 0, np.pi / 2, 0, 0, 0, np.zeros(6)])
        p0, p1 = c.forward(x0).pivot, c.forward(x1).pivot
        np.testing.assert_allclose(p1, p0, atol=1e-14)  # pelvis stays put
        hip0 = c.forward(x0).joint_positions[1] - p0
        hip1 = c.forward(x1).joint_positions[1] - p1
        np.testing.assert_allclose(hip1, [-hip0[1], hip0[0], hip0[2]], atol=1e-14)

    def test_root_translation_moves_pivot(self):
        c = leg()
        x0 = set_angles(c, {}, root=[0.3, -0.2, 0.1, 0, 0, 0])
        x1 = c.retract(x0, np.r_[0, 0, 0, 0.1, 0.2, 0.3, np.zeros(6)])
        np.testing.assert_allclose(c.forward(x1).pivot - c.forward(x0).pivot, [0.1, 0.2, 0.3], atol=1e-14)

    def test_angles_add(self):
        c = leg()
        x1 = c.retract(c.rest_pose(), np.r_[np.zeros(6), 0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
        np.testing.assert_allclose(x1[6:], [0.1, 0.2, 0.3, 0.4, 0.5, 0.6])


class TestLocal:
    def test_inverts_retract(self):
        c = leg()
        rng = np.random.default_rng(7)
        for _ in range(5):
            x = rng.normal(scale=0.7, size=12)
            d = rng.normal(scale=0.5, size=12)
            np.testing.assert_allclose(c.local(x, c.retract(x, d)), d, atol=1e-12)


class TestClamp:
    def test_clips_only_limited_dofs(self):
        c = leg()
        x = c.clamp(set_angles(c, {"shin.L:0": -1.0, "thigh.L:0": -5.0}))
        assert x[c.layout.index("shin.L:0")] == 0.0
        assert x[c.layout.index("thigh.L:0")] == -5.0
