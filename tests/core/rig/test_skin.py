"""Vertex-group weights onto the chain's segments; Blender's linear blend reproduced; meshes not skinned."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.rig.armature import ArmatureData
from drapecap.core.rig.errors import RigError
from drapecap.core.rig.pose_bones import bone_locals
from drapecap.core.rig.skin import SkinnedMesh, joint_weights, subject_skin
from drapecap.core.rig.subject_chain import build_subject_chain


def _mesh(groups: list[str], W: np.ndarray, name: str = "Body", seed: int = 0) -> SkinnedMesh:
    V = np.random.default_rng(seed).uniform([-0.2, -0.2, 0.0], [0.2, 0.2, 1.3], (len(W), 3))
    return SkinnedMesh(name, V, np.zeros((0, 3), dtype=int), tuple(groups), W)


def _blender_deform(arm: ArmatureData, P: dict, mesh: SkinnedMesh) -> np.ndarray:
    """Blender's Armature modifier: normalised sum over deform bones of w A P R^-1 A^-1 X (vertices without weight stay)."""
    A, Ai = arm.matrix_world, np.linalg.inv(arm.matrix_world)
    X = np.c_[mesh.vertices, np.ones(len(mesh.vertices))]
    acc, tot = np.zeros((len(X), 3)), np.zeros(len(X))
    for g, name in enumerate(mesh.group_names):
        if name in arm and arm.bone(name).use_deform:
            M = A @ P[name] @ np.linalg.inv(arm.bone(name).rest_local) @ Ai
            acc += mesh.weights[:, g, None] * (X @ M.T)[:, :3]
            tot += mesh.weights[:, g]
    out = mesh.vertices.copy()
    ok = tot > 0
    out[ok] = acc[ok] / tot[ok, None]
    return out


class TestJointWeights:
    def test_bones_give_their_weight_to_their_segment(self, scheme_rig):
        sub = build_subject_chain(scheme_rig("rigify")[0])
        groups = ["DEF-thigh.L", "DEF-thigh.L.001", "DEF-toe.R", "DEF-spine.001", "skirt_pin"]
        W = np.array([[0.5, 0.5, 0, 0, 1.0], [0, 0.2, 0.3, 0.5, 0], [0, 0, 0, 0, 1.0]])
        J = joint_weights(sub, _mesh(groups, W))
        ji = sub.chain.joint_index
        expected = np.zeros((3, 7))
        expected[0, ji("thigh.L")] = 1.0
        expected[1, [ji("thigh.L"), ji("foot.R"), ji("pelvis")]] = [0.2, 0.3, 0.5]
        np.testing.assert_allclose(J, expected)
        np.testing.assert_array_equal(np.flatnonzero(J.sum(axis=1) <= 0), [2])  # the pin group is no bone

    def test_non_deform_bones_are_ignored(self, rigs):
        bones, _ = rigs.scheme_bones("blender")
        arm = rigs.make_armature(bones, use_deform=[b[0] != "shin.L" for b in bones])
        sub = build_subject_chain(arm)
        J = joint_weights(sub, _mesh(["shin.L", "thigh.L"], np.array([[0.9, 0.1]])))
        assert J[0, sub.chain.joint_index("shin.L")] == 0.0 and J[0, sub.chain.joint_index("thigh.L")] == 0.1

    def test_mesh_not_skinned_to_this_armature(self, scheme_rig):
        sub = build_subject_chain(scheme_rig("mixamo")[0])
        with pytest.raises(RigError, match="mesh 'Body' has no vertex groups named after deform bones of armature "
                                           "'mixamo_rig'.*thigh.L.*is it skinned to this armature"):
            joint_weights(sub, _mesh(["thigh.L", "shin.L"], np.ones((4, 2))))

    def test_mesh_without_leg_weights(self, scheme_rig):
        sub = build_subject_chain(scheme_rig("mixamo")[0])
        with pytest.raises(RigError, match=r"mesh 'Torso' has no weights for the leg bones of armature 'mixamo_rig' "
                                           r"\(mixamorig:LeftUpLeg, "):
            joint_weights(sub, _mesh(["mixamorig:Spine", "mixamorig:LeftLeg"], np.array([[1.0, 0.0]] * 3), "Torso"))


class TestSubjectSkin:
    def test_matches_blenders_linear_blend(self, rigs, scheme_rig, scheme):
        arm, _ = scheme_rig(scheme)
        sub = build_subject_chain(arm)
        rng = np.random.default_rng(5)
        groups = arm.names
        W = rng.uniform(0, 1, (200, len(groups))) * (rng.uniform(0, 1, (200, len(groups))) < 0.2)
        W[:, groups.index(sub.roles["shin.L"])] += 0.01  # every vertex weighted
        x = sub.chain.rest_pose()
        x[:6] = rng.normal(0, 0.3, 6)
        lo, hi = sub.chain.limits.T
        x[6:] = rng.uniform(lo, hi)
        fk = sub.chain.forward(x)
        moved = [sub.roles["pelvis"]] + arm.descendants(sub.roles["pelvis"])
        groups_moved = [g for g in groups if g in moved]
        mesh = _mesh(groups_moved, W[:, [groups.index(g) for g in groups_moved]])
        P = rigs.blender_pose(arm, bone_locals(sub, fk))
        np.testing.assert_allclose(subject_skin(sub, mesh).pose_points(fk), _blender_deform(arm, P, mesh), atol=1e-12)

    def test_unweighted_vertices_go_to_the_pelvis(self, scheme_rig):
        sub = build_subject_chain(scheme_rig("blender")[0])
        skin = subject_skin(sub, _mesh(["thigh.L"], np.array([[1.0], [0.0]])))
        assert skin.influence_joints[1, 0] == sub.chain.joint_index("pelvis")


class TestSkinnedMesh:
    def test_shape_errors_name_the_mesh(self):
        with pytest.raises(RigError, match=r"mesh 'Body': weights must be \(N, G\) = \(3, 1\)"):
            SkinnedMesh("Body", np.zeros((3, 3)), np.zeros((0, 3), int), ("a",), np.zeros((3, 2)))
        with pytest.raises(RigError, match="mesh 'Body': triangles must be"):
            SkinnedMesh("Body", np.zeros((3, 3)), np.array([[0, 1, 3]]), ("a",), np.zeros((3, 1)))
