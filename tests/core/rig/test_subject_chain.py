"""The subject chain from rest geometry: layout, axes and their signs, limits, inverse kinematics of bone transforms."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.angles import body_angles
from drapecap.core.kinematics.twist import exp_so3
from drapecap.core.rig.armature import ArmatureData
from drapecap.core.rig.errors import RigError
from drapecap.core.rig.pose_bones import posed_matrices
from drapecap.core.rig.subject_chain import LIMITS_DEG, SubjectChain, build_subject_chain

X, Y, Z = np.eye(3)


def random_pose(sub: SubjectChain, seed: int, root: bool = True) -> np.ndarray:
    """A pose with random root motion and angles inside 80 % of every limit."""
    rng = np.random.default_rng(seed)
    x = sub.chain.rest_pose()
    if root:
        x[:3] = rng.normal(0, 0.5, 3)
        x[3:6] = rng.normal(0, 0.3, 3)
    lo, hi = sub.chain.limits.T
    x[6:] = lo + (hi - lo) * rng.uniform(0.1, 0.9, len(lo))
    return x


def posed_point(sub: SubjectChain, x: np.ndarray, role: str, point: np.ndarray) -> np.ndarray:
    G = sub.bone_transforms(sub.chain.forward(x))[role]
    return G[:3, :3] @ point + G[:3, 3]


def set_angle(sub: SubjectChain, role: str, dof: str, deg: float) -> np.ndarray:
    x = sub.chain.rest_pose()
    x[sub.angle_index(role, dof)] = np.radians(deg)
    return x


class TestBuildSubjectChain:
    def test_layout(self, scheme_rig):
        sub = build_subject_chain(scheme_rig("mixamo")[0])
        assert sub.chain.names == ["pelvis", "thigh.L", "shin.L", "foot.L", "thigh.R", "shin.R", "foot.R"]
        assert sub.chain.layout.size == 6 + 2 * (3 + 1 + 3)
        assert sub.angle_index("shin.R", "flexion") == sub.chain.layout.index("shin.R:0") == 6 + 7 + 3
        with pytest.raises(RigError, match="joint 'shin.L' has no DoF 'rotation'"):
            sub.angle_index("shin.L", "rotation")

    def test_joint_positions_are_bone_heads(self, scheme_rig):
        arm, roles = scheme_rig("unreal")
        sub = build_subject_chain(arm)
        for role, bone in roles.items():
            np.testing.assert_array_equal(sub.chain.rest_positions[sub.chain.joint_index(role)], arm.head(bone))

    def test_same_chain_for_every_scheme(self, scheme_rig, scheme):
        ref = build_subject_chain(scheme_rig("blender")[0]).chain
        chain = build_subject_chain(scheme_rig(scheme)[0]).chain
        assert chain.layout.names == ref.layout.names
        np.testing.assert_allclose(chain.dof_axes, ref.dof_axes, atol=1e-12)
        np.testing.assert_allclose(chain.rest_positions[1:], ref.rest_positions[1:], atol=1e-12)
        np.testing.assert_allclose(chain.limits, ref.limits, atol=1e-12)

    def test_axes_do_not_depend_on_bone_rolls(self, rigs, scheme_rig):
        ref = build_subject_chain(scheme_rig("blender")[0]).chain
        bones, _ = rigs.scheme_bones("blender")
        rolls = np.random.default_rng(3).uniform(-np.pi, np.pi, len(bones))
        chain = build_subject_chain(rigs.make_armature(bones, rolls=rolls)).chain
        np.testing.assert_allclose(chain.dof_axes, ref.dof_axes, atol=1e-12)

    def test_axes_follow_the_object_transform(self, scheme_rig):
        A = np.eye(4)
        A[:3, :3] = 2.0 * exp_so3([0.3, -0.2, 1.1])
        A[:3, 3] = [1.0, 2.0, 3.0]
        ref = build_subject_chain(scheme_rig("cmu")[0]).chain
        chain = build_subject_chain(scheme_rig("cmu", matrix_world=A)[0]).chain
        np.testing.assert_allclose(chain.dof_axes, ref.dof_axes @ (A[:3, :3] / 2).T, atol=1e-12)

    def test_default_geometry_axes(self, scheme_rig):
        """Pinned: hip (-X, ~-Y, T) left / (-X, ~+Y, -T) right, knee +X, ankle flexion -X, for the rig facing -Y."""
        sub = build_subject_chain(scheme_rig("blender")[0])
        T = np.array([0, -0.012, -0.42]) / np.hypot(0.012, 0.42)
        np.testing.assert_allclose(sub.frames["thigh.L"], [-X, np.cross(T, X) / np.linalg.norm(np.cross(T, X)), T],
                                   atol=1e-12)
        np.testing.assert_allclose(sub.chain.dof_axes[sub.angle_index("thigh.R", "flexion") - 6], -X, atol=1e-12)
        np.testing.assert_allclose(sub.frames["thigh.R"][2], -T, atol=1e-12)
        np.testing.assert_allclose(sub.frames["shin.L"][0], X, atol=1e-12)
        np.testing.assert_allclose(sub.frames["shin.R"][0], X, atol=1e-12)
        np.testing.assert_allclose(sub.frames["foot.L"][0], -X, atol=1e-12)
        assert sub.knee_rest_bend["L"] == pytest.approx(2 * np.arctan2(0.012, 0.42), abs=1e-12)


class TestKneeHinge:
    def _leg(self, rigs, knee: np.ndarray, ankle: np.ndarray, hip_x: float = 0.1) -> ArmatureData:
        bones = [("pelvis", None, [0, 0, 1.0], [0, 0, 1.2])]
        for s, sx in (("L", 1), ("R", -1)):
            m = np.array([sx, 1, 1])
            bones += [(f"thigh.{s}", "pelvis", m * [hip_x, 0, 0.92], m * knee), (f"shin.{s}", f"thigh.{s}", m * knee, m * ankle),
                      (f"foot.{s}", f"shin.{s}", m * ankle, m * (ankle + [0, -0.15, -0.06]))]
        return rigs.make_armature(bones)

    def test_bent_rest_knee_gives_the_bend_axis(self, rigs):
        # the leg turned 20 deg toes-out about the vertical, knee bent 20 deg: the hinge turns with it
        R = exp_so3([0, 0, np.radians(20)])
        hip = np.array([0.1, 0, 0.92])
        knee = hip + R @ (0.42 * np.array([0, -np.sin(0.17), -np.cos(0.17)]))
        ankle = knee + R @ (0.42 * np.array([0, np.sin(0.17), -np.cos(0.17)]))
        sub = build_subject_chain(self._leg(rigs, knee, ankle))
        np.testing.assert_allclose(sub.frames["shin.L"][0], R @ X, atol=1e-12)
        np.testing.assert_allclose(sub.frames["shin.R"][0], R.T @ X, atol=1e-12)  # mirrored leg
        assert sub.knee_rest_bend["L"] == pytest.approx(0.34, abs=1e-12)
        lo, hi = np.degrees(sub.chain.limits[sub.angle_index("shin.L", "flexion") - 6])
        assert (lo, hi) == pytest.approx((-np.degrees(0.34), 150 - np.degrees(0.34)))

    def test_frontal_bend_is_not_a_hinge(self, rigs):
        # knock-knee rest pose: thighs slope inward, shins vertical -> hinge = lateral orthogonalised to the shin
        sub = build_subject_chain(self._leg(rigs, np.array([0.04, 0, 0.5]), np.array([0.04, 0, 0.08]), hip_x=0.14))
        np.testing.assert_allclose(sub.frames["shin.L"][0], X, atol=1e-12)
        np.testing.assert_allclose(sub.frames["shin.R"][0], X, atol=1e-12)
        assert sub.knee_rest_bend["L"] == pytest.approx(0.0, abs=1e-12)


class TestDegenerate:
    def test_zero_length_shin(self, rigs):
        bones, _ = rigs.scheme_bones("blender")
        bones = [(n, p, h, t) if n != "foot.R" else (n, p, rigs.landmarks("R")["knee"], t) for n, p, h, t in bones]
        with pytest.raises(RigError, match=r"armature 'Armature': the joints at the heads of 'shin.R' \(shin.R\) and "
                                           r"'foot.R' \(foot.R\) coincide"):
            build_subject_chain(rigs.make_armature(bones))


class TestSigns:
    """Positive angles are the anatomical directions on both legs (rig faces -Y, left = +X)."""

    @pytest.fixture
    def sub(self, scheme_rig) -> SubjectChain:
        return build_subject_chain(scheme_rig("blender")[0])

    @pytest.mark.parametrize("side, out", [("L", 1.0), ("R", -1.0)])
    def test_directions(self, sub, side, out):
        arm = sub.armature
        hip, knee, ankle = (arm.head(sub.roles[f"{r}.{side}"]) for r in ("thigh", "shin", "foot"))
        toe = arm.tail(sub.roles[f"foot.{side}"])
        move = lambda role, dof, p: posed_point(sub, set_angle(sub, f"{role}.{side}", dof, 10.0), f"{role}.{side}", p) - p
        assert move("thigh", "flexion", knee)[1] < -0.05  # knee forward
        assert out * move("thigh", "abduction", knee)[0] > 0.05  # knee away from the midline
        assert out * move("thigh", "rotation", knee + [0, -0.1, 0])[0] < -0.01  # front of the thigh turns medially
        assert move("shin", "flexion", ankle)[1] > 0.05  # ankle backward
        assert move("foot", "flexion", toe)[2] > 0.01  # toes up (dorsiflexion)
        assert out * move("foot", "adduction", toe)[0] < -0.01  # toes turn in
        assert abs(move("foot", "adduction", toe)[2]) < 1e-3  # about a near-vertical axis: toes stay level
        assert out * move("foot", "inversion", ankle + [0, 0, -0.05])[0] < -0.005  # sole turns medially

    def test_limits_degrees(self, sub):
        lim = np.degrees(sub.chain.limits)
        i = sub.angle_index
        assert lim[i("thigh.L", "flexion") - 6].tolist() == pytest.approx(LIMITS_DEG["thigh"][0])
        assert lim[i("thigh.R", "abduction") - 6].tolist() == pytest.approx(LIMITS_DEG["thigh"][1])
        assert lim[i("thigh.R", "rotation") - 6].tolist() == pytest.approx(LIMITS_DEG["thigh"][2])
        assert lim[i("foot.L", "adduction") - 6].tolist() == pytest.approx(LIMITS_DEG["foot"][1])
        assert lim[i("foot.R", "inversion") - 6].tolist() == pytest.approx(LIMITS_DEG["foot"][2])
        bend = np.degrees(sub.knee_rest_bend["L"])
        assert lim[i("shin.L", "flexion") - 6].tolist() == pytest.approx([-bend, 150 - bend])


class TestClinicalAngles:
    """On an axis-aligned rig (core.angles' rest frames) the chain angles are core.angles' clinical angles."""

    def test_equal_to_core_angles(self, rigs):
        bones, rolls = [("pelvis", None, [0, 0, 1.0], [0, 0, 1.15]), ("spine", "pelvis", [0, 0, 1.15], [0, 0, 1.4])], [0, 0]
        for s, sx in (("L", 0.1), ("R", -0.1)):
            bones += [(f"thigh.{s}", "pelvis", [sx, 0, 0.9], [sx, 0, 0.5]), (f"shin.{s}", f"thigh.{s}", [sx, 0, 0.5], [sx, 0, 0.1]),
                      (f"foot.{s}", f"shin.{s}", [sx, 0, 0.1], [sx, -0.15, 0.1])]
            rolls += [0, 0, np.pi]
        arm = rigs.make_armature(bones, rolls=rolls)
        sub = build_subject_chain(arm)
        for seed in range(5):
            x = random_pose(sub, seed)
            P = posed_matrices(sub, sub.chain.forward(x), bones=arm.names)
            clin = body_angles({b: arm.matrix_world @ M for b, M in P.items()})
            for side in ("L", "R"):
                for (role, dof), col in {("thigh", "flexion"): "hip_flexion", ("thigh", "abduction"): "hip_abduction",
                                         ("thigh", "rotation"): "hip_internal_rotation", ("shin", "flexion"): "knee_flexion",
                                         ("foot", "flexion"): "ankle_dorsiflexion",
                                         ("foot", "adduction"): "ankle_adduction",
                                         ("foot", "inversion"): "ankle_inversion"}.items():
                    assert clin[f"{col}_{side}"] == pytest.approx(np.degrees(x[sub.angle_index(f"{role}.{side}", dof)]),
                                                                  abs=1e-9)
                for col in ("knee_adduction", "knee_internal_rotation"):
                    assert clin[f"{col}_{side}"] == pytest.approx(0.0, abs=1e-9)
            head = sub.chain.forward(x).joint_positions[0]
            assert [clin["pelvis_x"], clin["pelvis_y"], clin["pelvis_z"]] == pytest.approx(head.tolist(), abs=1e-12)


class TestPoseFromTransforms:
    def test_round_trip(self, scheme_rig, scheme):
        sub = build_subject_chain(scheme_rig(scheme)[0])
        for seed in range(3):
            x = random_pose(sub, seed)
            back = sub.pose_from_transforms(sub.bone_transforms(sub.chain.forward(x)))
            np.testing.assert_allclose(back, x, atol=1e-10)

    def test_unrepresentable_knee_rotation_is_dropped(self, scheme_rig):
        sub = build_subject_chain(scheme_rig("blender")[0])
        x = set_angle(sub, "shin.L", "flexion", 40.0)
        G = sub.bone_transforms(sub.chain.forward(x))
        knee = sub.chain.rest_positions[sub.chain.joint_index("shin.L")]
        twist = np.eye(4)
        twist[:3, :3] = exp_so3(0.05 * sub.frames["shin.L"][2])  # axial twist of the shin in its rest frame
        twist[:3, 3] = knee - twist[:3, :3] @ knee
        G["shin.L"] = G["shin.L"] @ twist
        back = sub.pose_from_transforms(G)
        assert np.degrees(back[sub.angle_index("shin.L", "flexion")]) == pytest.approx(40.0, abs=1e-9)

    def test_missing_role(self, scheme_rig):
        sub = build_subject_chain(scheme_rig("blender")[0])
        G = sub.bone_transforms(sub.chain.forward(sub.chain.rest_pose()))
        del G["foot.R"]
        with pytest.raises(RigError, match=r"missing transforms for roles \['foot.R'\]"):
            sub.pose_from_transforms(G)


class TestSegments:
    @pytest.mark.parametrize("rig_scheme, bone, role", [
        ("rigify", "DEF-thigh.L.001", "thigh.L"), ("rigify", "DEF-shin.R.001", "shin.R"), ("rigify", "DEF-toe.L", "foot.L"),
        ("rigify", "DEF-pelvis.L", "pelvis"), ("rigify", "DEF-spine.001", "pelvis"), ("rigify", "root", "pelvis"),
        ("rigify", "ORG-shin.L", "pelvis"), ("cmu", "LHipJoint", "pelvis"), ("unreal", "calf_twist_01_l", "shin.L"),
        ("unreal", "ball_r", "foot.R"), ("makehuman", "upperleg02.L", "thigh.L"), ("mixamo", "mixamorig:Spine", "pelvis"),
    ])
    def test_nearest_chain_ancestor(self, scheme_rig, rig_scheme, bone, role):
        assert build_subject_chain(scheme_rig(rig_scheme)[0]).segment[bone] == role
