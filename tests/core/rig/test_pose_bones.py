"""Pose bones from chain poses and back: Blender's matrix_basis relation, intermediate bones, local-axis independence."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.kinematics.twist import exp_so3
from drapecap.core.rig.armature import ArmatureData, Bone
from drapecap.core.rig.errors import RigError
from drapecap.core.rig.pose_bones import bone_locals, pose_from_bone_matrices, posed_matrices, written_bones
from drapecap.core.rig.subject_chain import build_subject_chain

X = np.array([1.0, 0, 0])


def _pose(sub, seed):
    rng = np.random.default_rng(seed)
    x = sub.chain.rest_pose()
    x[:3], x[3:6] = rng.normal(0, 0.5, 3), rng.normal(0, 0.3, 3)
    lo, hi = sub.chain.limits.T
    x[6:] = lo + (hi - lo) * rng.uniform(0.1, 0.9, len(lo))
    return x


def _object_transform() -> np.ndarray:
    A = np.eye(4)
    A[:3, :3] = 0.01 * exp_so3([np.pi / 2, 0, 0.3])
    A[:3, 3] = [0.5, -1.0, 0.2]
    return A


class TestWrittenBones:
    def test_rigify_includes_the_bones_between_chain_bones(self, scheme_rig):
        sub = build_subject_chain(scheme_rig("rigify")[0])
        assert written_bones(sub) == ["DEF-spine", "DEF-pelvis.L", "DEF-thigh.L", "DEF-thigh.L.001", "DEF-shin.L",
                                      "DEF-shin.L.001", "DEF-foot.L", "DEF-pelvis.R", "DEF-thigh.R", "DEF-thigh.R.001",
                                      "DEF-shin.R", "DEF-shin.R.001", "DEF-foot.R"]

    def test_cmu_hip_joint(self, scheme_rig):
        sub = build_subject_chain(scheme_rig("cmu")[0])
        assert written_bones(sub)[:3] == ["Hips", "LHipJoint", "LeftHip"]

    def test_refuses_non_default_inheritance(self, scheme_rig):
        arm, _ = scheme_rig("blender")
        bones = [Bone(b.name, b.parent, b.head, b.tail, b.rest_local, default_inherit=b.name != "shin.R")
                 for b in arm.bones.values()]
        sub = build_subject_chain(ArmatureData(arm.name, bones))
        with pytest.raises(RigError, match="bone 'shin.R' does not inherit its parent's transform the default way"):
            written_bones(sub)


class TestBoneLocals:
    def test_rest_pose_is_identity(self, scheme_rig, scheme):
        sub = build_subject_chain(scheme_rig(scheme, matrix_world=_object_transform())[0])
        for b, M in bone_locals(sub, sub.chain.forward(sub.chain.rest_pose())).items():
            np.testing.assert_allclose(M, np.eye(4), atol=1e-12, err_msg=b)

    def test_blender_relation_reproduces_the_chain(self, rigs, scheme_rig, scheme):
        """Posing the locals the way Blender does gives every bone below the pelvis the chain's motion (spine, toes too)."""
        arm, _ = scheme_rig(scheme, matrix_world=_object_transform())
        sub = build_subject_chain(arm)
        fk = sub.chain.forward(_pose(sub, 1))
        locals_ = bone_locals(sub, fk)
        P = rigs.blender_pose(arm, locals_)
        moved = [sub.roles["pelvis"]] + arm.descendants(sub.roles["pelvis"])
        expected = posed_matrices(sub, fk, bones=moved)
        for b in moved:
            np.testing.assert_allclose(P[b], expected[b], atol=1e-10, err_msg=b)
        for b in set(written_bones(sub)) - set(sub.roles.values()):
            np.testing.assert_allclose(locals_[b], np.eye(4), atol=1e-10, err_msg=b)
        head = lambda b: (arm.matrix_world @ P[b])[:3, 3]
        np.testing.assert_allclose(head(sub.roles["foot.L"]), fk.joint_positions[sub.chain.joint_index("foot.L")],
                                   atol=1e-12)

    def test_root_parent_pose_is_taken_into_account(self, rigs, scheme_rig):
        arm, _ = scheme_rig("unreal")  # pelvis below a root bone
        sub = build_subject_chain(arm)
        fk = sub.chain.forward(_pose(sub, 2))
        root_basis = np.eye(4)
        root_basis[:3, :3] = exp_so3([0, 0, 0.7])
        root_basis[:3, 3] = [0.1, 0.2, 0.0]
        root_posed = arm.bone("root").rest_local @ root_basis
        P = rigs.blender_pose(arm, {"root": root_basis, **bone_locals(sub, fk, root_parent_posed=root_posed)})
        np.testing.assert_allclose(P["calf_l"], posed_matrices(sub, fk)["calf_l"], atol=1e-10)


class TestPoseFromBoneMatrices:
    def test_round_trip(self, rigs, scheme_rig, scheme):
        arm, _ = scheme_rig(scheme, matrix_world=_object_transform())
        sub = build_subject_chain(arm)
        for seed in range(3):
            x = _pose(sub, seed)
            P = rigs.blender_pose(arm, bone_locals(sub, sub.chain.forward(x)))
            np.testing.assert_allclose(pose_from_bone_matrices(sub, P), x, atol=1e-9)

    def test_missing_bone(self, rigs, scheme_rig):
        arm, _ = scheme_rig("mixamo")
        sub = build_subject_chain(arm)
        P = rigs.blender_pose(arm, {})
        del P["mixamorig:RightFoot"]
        with pytest.raises(RigError, match=r"no posed matrix for bone 'mixamorig:RightFoot' \(foot.R\)"):
            pose_from_bone_matrices(sub, P)


class TestLocalAxesDoNotMatter:
    """Same leg geometry, different bone rolls (knee bending about its local Z instead of X): same result."""

    def test_knee_flexion_60_degrees(self, rigs):
        bones, _ = rigs.scheme_bones("blender")
        arm_x = rigs.make_armature(bones)  # roll 0: shin's local X is the lateral axis
        rolls = [np.pi / 2 if b[0].startswith("shin") else r for b, r in
                 zip(bones, np.random.default_rng(7).uniform(-np.pi, np.pi, len(bones)))]
        arm_z = rigs.make_armature(bones, rolls=rolls)
        shin_local = arm_z.bone("shin.L").rest_local[:3, :3]
        assert abs(shin_local[:, 2] @ X) > 0.999  # the shin's local Z is now the medio-lateral axis
        results = []
        for arm in (arm_x, arm_z):
            sub = build_subject_chain(arm)
            x = sub.chain.rest_pose()
            i = sub.angle_index("shin.L", "flexion")
            x[i] = np.radians(60.0)
            P = rigs.blender_pose(arm, bone_locals(sub, sub.chain.forward(x)))
            back = pose_from_bone_matrices(sub, P)
            assert np.degrees(back[i]) == pytest.approx(60.0, abs=1e-6)
            np.testing.assert_allclose(np.delete(back, i), 0.0, atol=1e-9)
            world = {b: arm.matrix_world @ P[b] @ np.linalg.inv(arm.bone(b).rest_local) for b in arm.names}
            results.append((sub.chain.dof_axes[i - 6], world, {b: (arm.matrix_world @ P[b])[:3, 3] for b in arm.names}))
        np.testing.assert_allclose(results[0][0], results[1][0], atol=1e-12)
        for b in arm_x.names:
            np.testing.assert_allclose(results[0][1][b], results[1][1][b], atol=1e-10, err_msg=b)
            np.testing.assert_allclose(results[0][2][b], results[1][2][b], atol=1e-12, err_msg=b)
