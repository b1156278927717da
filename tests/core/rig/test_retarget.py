"""Retargeting between rigs with different names, rest poses, rolls and leg lengths (pure numpy).

The rigs here (also used by tests/blender/operators/test_retarget.py through :func:`rig_bones`):
``source`` Blender names, straight legs, roll 0 (knee about local X); ``mixamo`` an A-pose (legs spread
3 deg (*)), wider hips, longer legs, other rolls; ``rigify`` DEF- bones with twist bones, a root bone, the
knee bent forward at rest, shorter legs, other rolls. All face -Y (Blender's front view), +Z up.

(*) The spread is 3 deg because Blender (5.0) computes ``Bone.matrix_local`` of a bone pointing 4..15 deg
off antiparallel to an upward parent (a thigh under Mixamo's Hips) with 1e-5..6e-5 of non-orthogonality,
which ``ArmatureData`` refuses (rigid check at 1e-5): a limitation of core/rig/armature.py, reported.
"""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.kinematics.twist import exp_so3
from drapecap.core.rig.armature import ArmatureData
from drapecap.core.rig.errors import RigError
from drapecap.core.rig.pose_bones import bone_locals, pose_from_bone_matrices, posed_matrices
from drapecap.core.rig.retarget import (heading_alignment, leg_length, nearest_rotation, plan_retarget,
                                        retarget_pose, retargeted_rest_pose, segment_frame, source_rest_world)
from drapecap.core.rig.roles import ROLES, find_roles
from drapecap.core.rig.subject_chain import build_subject_chain
from drapecap.core.tracker.metrics import chain_angles_deg

SPREAD_DEG = 3.0  # the Mixamo rig's A-pose: each leg turned outward about the forward axis (*)
_SIDES = {"L": 1.0, "R": -1.0}
_NAMES = {"L": "Left", "R": "Right"}


def _leg(side: str, hip_x: float, hip_z: float, thigh: float, shin: float, spread_deg: float = 0.0,
         knee_forward: float = 0.0) -> dict[str, np.ndarray]:
    """Joint landmarks of one leg: straight (optionally spread outward), or with the knee pushed forward."""
    sx = _SIDES[side]
    a = np.radians(spread_deg)
    d = np.array([sx * np.sin(a), 0.0, -np.cos(a)])
    hip = np.array([sx * hip_x, 0.0, hip_z])
    knee = hip + thigh * d + [0.0, -knee_forward, 0.0]
    ankle = hip + (thigh + shin) * d
    toe = ankle + [sx * 0.02, -0.14, -0.06]
    return {"hip": hip, "knee": knee, "ankle": ankle, "toe": toe, "toe_end": toe + [sx * 0.01, -0.05, 0.0],
            "mid_thigh": (hip + knee) / 2, "mid_shin": (knee + ankle) / 2}


def rig_bones(kind: str) -> list[tuple[str, str | None, np.ndarray, np.ndarray, float]]:
    """(name, parent, head, tail, roll) in armature space for ``source``, ``mixamo`` or ``rigify``."""
    out: list[tuple] = []
    if kind == "source":
        pelvis = np.array([0.0, 0.0, 1.0])
        out += [("pelvis", None, pelvis, pelvis + [0, 0, 0.15], 0.0), ("spine", "pelvis", pelvis + [0, 0, 0.15],
                                                                      pelvis + [0, 0, 0.4], 0.0)]
        for s in _SIDES:
            p = _leg(s, 0.1, 0.92, 0.42, 0.42)
            out += [(f"thigh.{s}", "pelvis", p["hip"], p["knee"], 0.0),
                    (f"shin.{s}", f"thigh.{s}", p["knee"], p["ankle"], 0.0),
                    (f"foot.{s}", f"shin.{s}", p["ankle"], p["toe"], 0.0),
                    (f"toe.{s}", f"foot.{s}", p["toe"], p["toe_end"], 0.0)]
    elif kind == "mixamo":
        pelvis = np.array([0.0, 0.0, 1.06])
        out += [("mixamorig:Hips", None, pelvis, pelvis + [0, 0, 0.12], 0.3),
                ("mixamorig:Spine", "mixamorig:Hips", pelvis + [0, 0, 0.12], pelvis + [0, 0, 0.35], 0.0)]
        for s in _SIDES:
            p = _leg(s, 0.12, 1.0, 0.5, 0.47, spread_deg=SPREAD_DEG)
            n = f"mixamorig:{_NAMES[s]}"
            out += [(f"{n}UpLeg", "mixamorig:Hips", p["hip"], p["knee"], _SIDES[s] * 0.6),
                    (f"{n}Leg", f"{n}UpLeg", p["knee"], p["ankle"], -_SIDES[s] * 0.4),
                    (f"{n}Foot", f"{n}Leg", p["ankle"], p["toe"], 1.1),
                    (f"{n}ToeBase", f"{n}Foot", p["toe"], p["toe_end"], 0.0)]
    elif kind == "rigify":
        pelvis = np.array([0.0, 0.0, 0.95])
        out += [("root", None, np.zeros(3), np.array([0.0, 0.3, 0.0]), 0.0),
                ("DEF-spine", "root", pelvis, pelvis + [0, 0, 0.13], 0.0),
                ("DEF-spine.001", "DEF-spine", pelvis + [0, 0, 0.13], pelvis + [0, 0, 0.3], 0.0)]
        for s in _SIDES:
            p = _leg(s, 0.09, 0.88, 0.4, 0.4, knee_forward=0.02)  # knee bent ~5.7 deg at rest
            out += [(f"DEF-pelvis.{s}", "DEF-spine", pelvis, p["hip"] + [0, -0.03, 0.1], 0.0),
                    (f"DEF-thigh.{s}", f"DEF-pelvis.{s}", p["hip"], p["mid_thigh"], -_SIDES[s] * 0.5),
                    (f"DEF-thigh.{s}.001", f"DEF-thigh.{s}", p["mid_thigh"], p["knee"], 0.2),
                    (f"DEF-shin.{s}", f"DEF-thigh.{s}.001", p["knee"], p["mid_shin"], 0.9),
                    (f"DEF-shin.{s}.001", f"DEF-shin.{s}", p["mid_shin"], p["ankle"], 0.1),
                    (f"DEF-foot.{s}", f"DEF-shin.{s}.001", p["ankle"], p["toe"], -0.7),
                    (f"DEF-toe.{s}", f"DEF-foot.{s}", p["toe"], p["toe_end"], 0.0)]
    else:
        raise ValueError(kind)
    return out


def make_rig(kind: str, matrix_world: np.ndarray | None = None) -> ArmatureData:
    bones = rig_bones(kind)
    return ArmatureData.from_heads_tails(kind, [b[0] for b in bones], [b[1] for b in bones], [b[2] for b in bones],
                                         [b[3] for b in bones], rolls=[b[4] for b in bones], matrix_world=matrix_world)


def source_motion(sub, n: int = 20) -> np.ndarray:
    """(n, P) chain poses: hip flexion -10..70, abduction, rotation, knee flexion 0..90, the pelvis walking, turning."""
    t = np.linspace(0.0, 1.0, n)
    head = sub.armature.head(sub.roles["pelvis"])
    poses = []
    for i, ti in enumerate(t):
        angles = np.zeros(sub.chain.n_dofs)
        x = sub.chain.rest_pose()
        for s, ph in (("L", 0.0), ("R", np.pi)):
            val = {("thigh", "flexion"): 30 + 40 * np.sin(2 * np.pi * ti + ph) if s == "L" else -10 + 20 * ti,
                   ("thigh", "abduction"): 15 * np.sin(3 * np.pi * ti + ph),
                   ("thigh", "rotation"): 20 * np.cos(2 * np.pi * ti + ph),
                   ("shin", "flexion"): 90 * ti if s == "L" else 45 * (1 - np.cos(2 * np.pi * ti)),
                   ("foot", "flexion"): 10 * np.sin(2 * np.pi * ti), ("foot", "inversion"): 5 * ti}
            for (r, dof), deg in val.items():
                rad = np.radians(deg) - (sub.knee_rest_bend[s] if r == "shin" else 0.0)  # anatomical knee angle
                x[sub.angle_index(f"{r}.{s}", dof)] = rad
        angles = x[6:]
        R = exp_so3([0.1 * np.sin(2 * np.pi * ti), 0.05 * ti, 0.6 * ti])
        root = np.eye(4)
        root[:3, :3] = R
        root[:3, 3] = head + [0.05 * i, -0.3 * ti, -0.08 * np.sin(np.pi * ti)] - R @ head
        poses.append(sub.chain.layout.join(root, angles))
    return np.array(poses)


def source_world(sub, x: np.ndarray) -> dict[str, np.ndarray]:
    """Role -> (4, 4) posed world matrix of the source's role bones for chain pose ``x``."""
    P = posed_matrices(sub, sub.chain.forward(x))
    return {r: sub.armature.matrix_world @ P[sub.roles[r]] for r in ROLES}


def plan(source: ArmatureData, target: ArmatureData, **kw):
    return plan_retarget(source, find_roles(source), target, find_roles(target), **kw)


def world_direction(arm: ArmatureData, posed: dict[str, np.ndarray], a: str, b: str) -> np.ndarray:
    """Unit world direction from bone a's posed head to bone b's posed head."""
    pa, pb = ((arm.matrix_world @ posed[n])[:3, 3] for n in (a, b))
    return (pb - pa) / np.linalg.norm(pb - pa)


def _object_transform() -> np.ndarray:
    A = np.eye(4)
    A[:3, :3] = 0.01 * exp_so3([np.pi / 2, 0.0, 0.0])  # a Mixamo FBX import: cm, Y-up rotated to Z-up
    A[:3, 3] = [1.5, 0.2, 0.0]
    return A


def _fbx_rig(kind: str) -> ArmatureData:
    """The rig with the same world geometry inside an object scaled 0.01 and rotated 90 deg about X."""
    A = _object_transform()
    Ai = np.linalg.inv(A)
    bones = rig_bones(kind)
    local = lambda p: Ai[:3, :3] @ (p + [1.5, 0.2, 0.0]) + Ai[:3, 3]
    # rolls are relative to the bone direction, which an object rotation about X keeps (up to the roll reference)
    return ArmatureData.from_heads_tails(kind, [b[0] for b in bones], [b[1] for b in bones],
                                         [local(b[2]) for b in bones], [local(b[3]) for b in bones],
                                         rolls=[b[4] for b in bones], matrix_world=A)


class TestNearestRotation:
    def test_scaled_noisy_rotation(self):
        R = exp_so3([0.3, -0.2, 1.1])
        M = np.eye(4)
        M[:3, :3] = 0.01 * R + 1e-9 * np.arange(9).reshape(3, 3)
        Rn = nearest_rotation(M)
        np.testing.assert_allclose(Rn, R, atol=1e-6)
        np.testing.assert_allclose(Rn @ Rn.T, np.eye(3), atol=1e-14)
        assert np.linalg.det(Rn) == pytest.approx(1.0)


class TestLegLength:
    def test_source(self):
        assert leg_length(build_subject_chain(make_rig("source"))) == pytest.approx(0.84, abs=1e-12)

    def test_spread_and_bend_do_not_change_it(self):
        assert leg_length(build_subject_chain(make_rig("mixamo"))) == pytest.approx(0.97, abs=1e-12)
        expected = 2 * np.hypot(0.4, 0.02)  # the bent knee: two hypotenuses
        assert leg_length(build_subject_chain(make_rig("rigify"))) == pytest.approx(expected, abs=1e-12)

    def test_object_scale_counts(self):
        assert leg_length(build_subject_chain(_fbx_rig("mixamo"))) == pytest.approx(0.97, abs=1e-9)


class TestHeadingAlignment:
    def test_same_facing_is_identity(self):
        a, b = build_subject_chain(make_rig("source")), build_subject_chain(make_rig("mixamo"))
        np.testing.assert_allclose(heading_alignment(a, b), np.eye(3), atol=1e-12)

    def test_target_turned_by_90_degrees(self):
        A = np.eye(4)
        A[:3, :3] = exp_so3([0.0, 0.0, np.pi / 2])
        a, b = build_subject_chain(make_rig("source")), build_subject_chain(make_rig("rigify", matrix_world=A))
        np.testing.assert_allclose(heading_alignment(a, b), A[:3, :3], atol=1e-12)
        np.testing.assert_allclose(heading_alignment(b, a), A[:3, :3].T, atol=1e-12)


class TestSegmentFrame:
    def test_mixamo_thigh_is_spread(self):
        sub = build_subject_chain(make_rig("mixamo"))
        B = segment_frame(sub, "thigh.L")
        np.testing.assert_allclose(B.T @ B, np.eye(3), atol=1e-12)
        assert np.linalg.det(B) == pytest.approx(1.0)
        a = np.radians(SPREAD_DEG)
        np.testing.assert_allclose(B[:, 0], [np.sin(a), 0.0, -np.cos(a)], atol=1e-12)
        np.testing.assert_allclose(abs(B[:, 1] @ [np.cos(a), 0.0, np.sin(a)]), 1.0, atol=1e-12)  # hinge, lateral

    def test_not_a_leg_role(self):
        with pytest.raises(RigError, match="'pelvis' is not a leg role"):
            segment_frame(build_subject_chain(make_rig("source")), "pelvis")


class TestPlanRetarget:
    def test_same_rig(self):
        arm = make_rig("source")
        p = plan(arm, arm)
        assert p.leg_scale == 1.0
        for role in ROLES:
            np.testing.assert_allclose(p.rest_match[role], np.eye(3), atol=1e-12, err_msg=role)
        assert p.bones[0] == "pelvis" and "spine" not in p.bones

    def test_mixamo_rest_match_is_the_spread(self):
        p = plan(make_rig("source"), make_rig("mixamo"))
        assert p.leg_scale == pytest.approx(0.97 / 0.84, abs=1e-12)
        for s, sx in _SIDES.items():
            expected = exp_so3([0.0, sx * np.radians(SPREAD_DEG), 0.0])  # about -Y (forward) for the left leg
            for r in ("thigh", "shin"):
                np.testing.assert_allclose(p.rest_match[f"{r}.{s}"], expected, atol=1e-12, err_msg=f"{r}.{s}")

    def test_without_rest_matching(self):
        p = plan(make_rig("source"), make_rig("mixamo"), match_rest=False)
        for role in ROLES:
            np.testing.assert_array_equal(p.rest_match[role], np.eye(3))

    def test_rigify_writes_twist_bones(self):
        p = plan(make_rig("source"), make_rig("rigify"))
        assert p.bones[:5] == ["DEF-spine", "DEF-pelvis.L", "DEF-thigh.L", "DEF-thigh.L.001", "DEF-shin.L"]

    def test_unrelated_rest_directions(self):
        src = make_rig("source")
        bones = rig_bones("source")
        # a target whose right shin points up from the knee (mapped explicitly): not the same limb
        bones = [(n, par, h, (2 * h - t) if n == "shin.R" else t, r) for n, par, h, t, r in bones]
        bones = [(n, par, (h + [0, 0, 0.84]) if n in ("foot.R", "toe.R") else h,
                  (t + [0, 0, 0.84]) if n in ("foot.R", "toe.R") else t, r) for n, par, h, t, r in bones]
        tgt = ArmatureData.from_heads_tails("upside", [b[0] for b in bones], [b[1] for b in bones],
                                            [b[2] for b in bones], [b[3] for b in bones])
        with pytest.raises(RigError, match=r"rest directions of 'shin.R' and 'shin.R' \(shin.R\) differ by 180 deg"):
            plan(src, tgt)


class TestRetargetPose:
    def test_onto_itself_gives_the_sources_locals(self):
        A = np.eye(4)
        A[:3, :3] = 0.5 * exp_so3([0.0, 0.0, 2.0])
        A[:3, 3] = [0.3, -2.0, 0.1]
        arm = make_rig("source", matrix_world=A)
        p = plan(arm, arm)
        sub = p.source
        for x in source_motion(sub, 4):
            got = retarget_pose(p, source_world(sub, x)).basis
            expected = bone_locals(sub, sub.chain.forward(x))
            assert list(got) == list(expected)
            for b in got:
                np.testing.assert_allclose(got[b], expected[b], atol=1e-10, err_msg=b)

    @pytest.mark.parametrize("kind", ["mixamo", "rigify"])
    def test_blender_relation(self, rigs, kind):
        """The basis, posed the way Blender does (P = P_parent (R_parent^-1 R) basis), gives the posed matrices."""
        p = plan(make_rig("source"), make_rig(kind))
        sub = p.source
        x = source_motion(sub, 5)[3]
        out = retarget_pose(p, source_world(sub, x))
        P = rigs.blender_pose(p.target.armature, out.basis)
        for b in p.bones:
            np.testing.assert_allclose(P[b], out.posed[b], atol=1e-12, err_msg=b)
            if b != p.target.roles["pelvis"]:
                np.testing.assert_allclose(out.basis[b][:3, 3], 0.0, atol=1e-12, err_msg=b)  # heads follow parents
        for b in ("DEF-thigh.L.001", "DEF-shin.R.001", "DEF-pelvis.L"):
            if b in out.basis:
                np.testing.assert_allclose(out.basis[b], np.eye(4), atol=1e-12, err_msg=b)

    @pytest.mark.parametrize("kind", ["mixamo", "rigify"])
    def test_same_visual_pose(self, kind):
        """World directions of thigh, shin and foot are the source's in every frame (rest poses matched)."""
        p = plan(make_rig("source"), make_rig(kind))
        src, tgt = p.source, p.target
        for x in source_motion(src):
            Ps = posed_matrices(src, src.chain.forward(x))
            Pt = retarget_pose(p, source_world(src, x)).posed
            for s in _SIDES:
                for a, b in (("thigh", "shin"), ("shin", "foot")):
                    ds = world_direction(src.armature, Ps, src.roles[f"{a}.{s}"], src.roles[f"{b}.{s}"])
                    dt = world_direction(tgt.armature, Pt, tgt.roles[f"{a}.{s}"], tgt.roles[f"{b}.{s}"])
                    np.testing.assert_allclose(dt, ds, atol=1e-12, err_msg=f"{kind} {a}.{s}")

    @pytest.mark.parametrize("kind", ["mixamo", "rigify"])
    def test_angles_preserved_up_to_the_rest_offset(self, kind):
        p = plan(make_rig("source"), make_rig(kind))
        src, tgt = p.source, p.target
        xs = source_motion(src)
        a_src = chain_angles_deg(src, xs)
        posed = [retarget_pose(p, source_world(src, x)).posed for x in xs]
        a_tgt = chain_angles_deg(tgt, np.array([pose_from_bone_matrices(tgt, P) for P in posed]))
        offset = chain_angles_deg(tgt, retargeted_rest_pose(p))
        rest = chain_angles_deg(src, src.chain.rest_pose())
        for s in _SIDES:
            for col in (f"knee_flexion_{s}", f"hip_flexion_{s}", f"hip_abduction_{s}", f"hip_internal_rotation_{s}"):
                np.testing.assert_allclose(a_tgt[col] - offset[col], a_src[col] - rest[col], atol=1e-9, err_msg=col)
            np.testing.assert_allclose(a_tgt[f"knee_flexion_{s}"], a_src[f"knee_flexion_{s}"], atol=1e-9)
            if kind == "mixamo":  # the A-pose: abduction reads the spread less, flexion and rotation unchanged
                np.testing.assert_allclose(offset[f"hip_abduction_{s}"], -SPREAD_DEG, atol=1e-9)
                np.testing.assert_allclose(a_tgt[f"hip_flexion_{s}"], a_src[f"hip_flexion_{s}"], atol=1e-9)
                np.testing.assert_allclose(a_tgt[f"hip_internal_rotation_{s}"], a_src[f"hip_internal_rotation_{s}"],
                                           atol=1e-9)
            else:  # the thigh tilted forward at rest: hip flexion reads the tilt difference less
                tilt_t, tilt_s = np.degrees(np.arctan2(0.02, 0.4)), 0.0
                np.testing.assert_allclose(offset[f"hip_flexion_{s}"], tilt_s - tilt_t, atol=1e-9)

    def test_plain_rest_relative_transfer(self):
        """match_rest=False: R_t = R_s R_s_rest^-1 R_t_rest for every role bone (world rotations)."""
        p = plan(make_rig("source"), make_rig("mixamo"), match_rest=False)
        src, tgt = p.source, p.target
        x = source_motion(src)[7]
        W = source_world(src, x)
        out = retarget_pose(p, W)
        for role in ROLES:
            Rs, Rs0 = W[role][:3, :3], src.armature.rest_world(src.roles[role])[:3, :3]
            Rt0 = tgt.armature.rest_world(tgt.roles[role])[:3, :3]
            np.testing.assert_allclose(out.posed[tgt.roles[role]][:3, :3], Rs @ Rs0.T @ Rt0, atol=1e-12, err_msg=role)

    def test_pelvis_location_scaled_by_leg_length(self):
        p = plan(make_rig("source"), make_rig("mixamo"))
        src, tgt = p.source, p.target
        x = source_motion(src)[-1]
        W = source_world(src, x)
        d = W["pelvis"][:3, 3] - src.armature.head("pelvis")
        assert np.linalg.norm(d) > 0.5
        head = retarget_pose(p, W).posed["mixamorig:Hips"][:3, 3]
        np.testing.assert_allclose(head, tgt.armature.head("mixamorig:Hips") + (0.97 / 0.84) * d, atol=1e-12)

    def test_object_transform_and_heading(self):
        """An FBX-style object (0.01 scale, 90 deg about X) and a target turned 90 deg about Z: the same angles."""
        src = make_rig("source")
        plain = plan(src, make_rig("mixamo"))
        fbx = plan(src, _fbx_rig("mixamo"))
        A = np.eye(4)
        A[:3, :3] = exp_so3([0.0, 0.0, np.pi / 2])
        turned = plan(src, make_rig("mixamo", matrix_world=A))
        x = source_motion(plain.source)[11]
        W = source_world(plain.source, x)
        poses = [pose_from_bone_matrices(q.target, retarget_pose(q, W).posed) for q in (plain, fbx, turned)]
        np.testing.assert_allclose(poses[1][6:], poses[0][6:], atol=1e-9)
        np.testing.assert_allclose(poses[2][6:], poses[0][6:], atol=1e-9)
        heads = [(q.target.armature.matrix_world @ retarget_pose(q, W).posed["mixamorig:Hips"])[:3, 3]
                 for q in (plain, turned)]
        d = heads[0] - plain.target.armature.head("mixamorig:Hips")
        np.testing.assert_allclose(heads[1], turned.target.armature.head("mixamorig:Hips") + A[:3, :3] @ d, atol=1e-12)

    def test_root_parent_pose(self, rigs):
        """A moved Rigify root: the basis compensates, the posed legs stay where the source puts them."""
        p = plan(make_rig("source"), make_rig("rigify"))
        W = source_world(p.source, source_motion(p.source)[5])
        arm = p.target.armature
        root_basis = np.eye(4)
        root_basis[:3, :3] = exp_so3([0.0, 0.0, 0.4])
        root_basis[:3, 3] = [0.2, -0.1, 0.0]
        root_posed = arm.bone("root").rest_local @ root_basis
        still, moved = retarget_pose(p, W), retarget_pose(p, W, root_parent_posed=root_posed)
        P = rigs.blender_pose(arm, {"root": root_basis, **moved.basis})
        for b in p.bones:
            np.testing.assert_allclose(P[b], still.posed[b], atol=1e-12, err_msg=b)
        assert not np.allclose(moved.basis["DEF-spine"], still.basis["DEF-spine"])

    def test_missing_role(self):
        p = plan(make_rig("source"), make_rig("mixamo"))
        W = source_rest_world(p)
        del W["shin.R"]
        with pytest.raises(RigError, match=r"no world matrix for the source's 'shin.R' \(shin.R\) bone"):
            retarget_pose(p, W)

    def test_bad_matrix(self):
        p = plan(make_rig("source"), make_rig("mixamo"))
        W = source_rest_world(p)
        W["foot.L"] = np.eye(3)
        with pytest.raises(RigError, match=r"'foot.L' \(foot.L\) world matrix must be a finite 4x4 matrix"):
            retarget_pose(p, W)


class TestRetargetedRestPose:
    def test_same_rest_pose_is_zero(self):
        arm = make_rig("source")
        np.testing.assert_allclose(retargeted_rest_pose(plan(arm, arm)), 0.0, atol=1e-12)
