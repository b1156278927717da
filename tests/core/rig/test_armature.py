"""Armature rest data: validation, hierarchy queries, Blender's rest matrix from head/tail/roll."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.kinematics.twist import exp_so3
from drapecap.core.rig.armature import ArmatureData, Bone, bone_rest_matrix
from drapecap.core.rig.errors import RigError


class TestBoneRestMatrix:
    def test_up(self):
        """Pinned: a bone along +Z with roll 0 has X = +X, Y = +Z, Z = -Y (Blender)."""
        M = bone_rest_matrix([1, 2, 3], [1, 2, 4])
        np.testing.assert_allclose(M, [[1, 0, 0, 1], [0, 0, -1, 2], [0, 1, 0, 3], [0, 0, 0, 1]], atol=1e-15)

    def test_down_and_minus_y(self):
        np.testing.assert_allclose(bone_rest_matrix([0, 0, 0], [0, 0, -1])[:3, :3], [[1, 0, 0], [0, 0, 1], [0, -1, 0]],
                                   atol=1e-15)
        np.testing.assert_allclose(bone_rest_matrix([0, 0, 0], [0, -2, 0])[:3, :3], np.diag([-1, -1, 1]), atol=1e-15)

    def test_roll_turns_about_the_bone(self):
        d = np.array([0.3, -0.5, 0.8])
        M0, M1 = bone_rest_matrix([0, 0, 0], d), bone_rest_matrix([0, 0, 0], d, roll=0.4)
        np.testing.assert_allclose(M1[:3, :3], exp_so3(0.4 * d / np.linalg.norm(d)) @ M0[:3, :3], atol=1e-15)
        np.testing.assert_allclose(M0[:3, 1], d / np.linalg.norm(d), atol=1e-15)
        assert np.linalg.det(M0[:3, :3]) == pytest.approx(1.0)

    def test_zero_length(self):
        with pytest.raises(RigError, match="bone 'x': head and tail coincide"):
            bone_rest_matrix([0, 0, 0], [0, 0, 0], where="bone 'x'")


class TestArmatureData:
    def _arm(self, **kw):
        return ArmatureData.from_heads_tails("Rig", ["a", "b", "c"], [None, "a", "b"],
                                             [[0, 0, 0], [0, 0, 1], [0, 0, 2]], [[0, 0, 1], [0, 0, 2], [0, 1, 2]], **kw)

    def test_hierarchy(self):
        arm = self._arm()
        assert arm.ancestors("c") == ["b", "a"] and arm.descendants("a") == ["b", "c"]
        assert arm.is_below("c", "a") and not arm.is_below("a", "c")
        assert arm.children["a"] == ["b"] and "c" in arm and list(arm) == ["a", "b", "c"]

    def test_world_positions(self):
        A = np.eye(4)
        A[:3, :3] = 2 * exp_so3([0, 0, np.pi / 2])
        A[:3, 3] = [1, 0, 0]
        arm = self._arm(matrix_world=A)
        np.testing.assert_allclose(arm.tail("c"), [1 - 2, 0, 4], atol=1e-12)
        np.testing.assert_allclose(arm.rest_world("c"), A @ arm.bone("c").rest_local)
        assert arm.scale == pytest.approx(2.0)

    def test_non_uniform_scale(self):
        with pytest.raises(RigError, match=r"armature 'Rig': object transform must be a rotation with uniform positive "
                                           r"scale, got scale \[1.0, 2.0, 1.0\]"):
            self._arm(matrix_world=np.diag([1.0, 2.0, 1.0, 1.0]))

    def test_unknown_parent_and_bone(self):
        b = Bone("a", "zz", np.zeros(3), np.ones(3), np.eye(4))
        with pytest.raises(RigError, match="bone 'a' has parent 'zz' which is not a bone"):
            ArmatureData("Rig", [b])
        with pytest.raises(RigError, match="armature 'Rig' has no bone 'q'"):
            self._arm().bone("q")

    def test_cycle(self):
        bones = [Bone("a", "b", np.zeros(3), np.ones(3), np.eye(4)), Bone("b", "a", np.zeros(3), np.ones(3), np.eye(4))]
        with pytest.raises(RigError, match="parent cycle"):
            ArmatureData("Rig", bones)

    def test_single_precision_rest_matrix_is_made_rigid(self):
        """Blender stores matrix_local in float32, up to ~6e-5 off orthonormal for a spread thigh."""
        M = bone_rest_matrix([0, 0, 1], [0.1, 0.05, 0.55])
        noisy = M.copy()
        noisy[:3, :3] += np.array([[6e-5, 0, 1e-5], [0, -4e-5, 0], [2e-5, 0, 5e-5]])
        arm = ArmatureData("Rig", [Bone("a", None, np.array([0, 0, 1.0]), np.array([0.1, 0.05, 0.55]), noisy)])
        R = arm.bone("a").rest_local[:3, :3]
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-14)
        np.testing.assert_allclose(R, M[:3, :3], atol=2e-4)

    def test_not_a_rotation(self):
        bad = np.diag([1.0, 1.0, 1.1, 1.0])
        with pytest.raises(RigError, match="bone 'a': rest_local must be a rigid 4x4 matrix"):
            ArmatureData("Rig", [Bone("a", None, np.zeros(3), np.ones(3), bad)])
