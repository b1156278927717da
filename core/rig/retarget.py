"""Retargeting: the motion of one armature's leg roles transferred to another armature (world-space rotations).

Per role bone ``r`` (parents first) and frame ``f``, with world rotations (object scale removed)::

    D_r(f) = Q  R_s(f) R_s_rest^-1  Q^-1        the source bone's world rotation from its rest, seen by the target
    W_r(f) = D_r(f)  C_r  R_t_rest              the target bone's world rotation

``Q`` turns the source's facing into the target's (a rotation about world +Z between the two body
frames' forward directions; the identity when both rigs face the same way). ``C_r`` matches the rest
poses: it turns the target's rest segment onto the source's rest segment, so that the avatar shows the
SAME visual pose as the source (world directions of thigh, shin and foot equal). The segment frames it
aligns are anatomical, not the bones' local axes (bone rolls and tails drop out)::

    thigh  long axis hip -> knee,    lateral axis: the knee hinge orthogonalised against it
    shin   long axis knee -> ankle,  lateral axis: the knee hinge
    foot   long axis ankle -> toe,   lateral axis: the ankle hinge
    pelvis no matching (C = identity): the pelvis bone's own rest orientation is arbitrary

With ``match_rest=False``, ``C = I``: the plain rest-relative transfer ``R_t = R_s R_s_rest^-1 R_t_rest``
(an A-pose avatar then keeps its spread legs on top of the motion).

Joint angles measured on the target in its own rest frame (:mod:`.subject_chain`) equal the source's
when the rest poses agree. When they differ, matching the rest poses moves the target's angles by a
constant rest offset: e.g. an A-pose target whose legs are spread 6 deg reads 6 deg less hip abduction
in every frame while its thigh points where the source's does; a rest thigh tilted forward by c reads
c less hip flexion. The anatomical knee angle (rest bend included) is unchanged by construction.
:func:`retargeted_rest_pose` gives the target's chain pose when the source stands in its rest pose,
i.e. those offsets.

Location: only the pelvis is translated; its head moves by the source pelvis head's displacement
from rest, rotated by ``Q`` and scaled by ``leg_scale`` = target leg length / source leg length
(hip -> knee -> ankle along the bones, mean of both legs, world metres; a proxy of the hip height
that does not depend on the rest pose's spread or knee bend). Every other written bone keeps its
head where its parent puts it (the target's own bone lengths). Target bones between two role bones
(twist bones, Rigify's ``DEF-pelvis.L``) follow their parent (identity ``matrix_basis``); bones not
on the leg chain (spine, toes) are not written.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np
from numpy.typing import ArrayLike

from ..kinematics.twist import exp_so3
from .armature import ArmatureData
from .errors import RigError
from .frame import toe_point
from .pose_bones import parent_frames, pose_from_bone_matrices, written_bones
from .roles import ROLES, SIDES
from .subject_chain import SubjectChain, build_subject_chain

MAX_REST_MISMATCH_DEG = 90.0  # rest segments farther apart than this are not the same limb


@dataclass(frozen=True)
class RetargetPlan:
    """Everything fixed for one source -> target pair (from the two rest poses).

    Attributes:
        source, target: the two subject chains (armature rest data + roles).
        heading: (3, 3) ``Q``, source facing -> target facing (rotation about world +Z).
        rest_match: role -> (3, 3) ``C_r`` (world, target rest segment -> source rest segment).
        leg_scale: target leg length / source leg length (pelvis displacement factor).
        bones: target bones written per frame, parents first (:func:`.pose_bones.written_bones`).
    """

    source: SubjectChain
    target: SubjectChain
    heading: np.ndarray
    rest_match: dict[str, np.ndarray]
    leg_scale: float
    bones: list[str]


@dataclass(frozen=True)
class RetargetedPose:
    """One frame on the target.

    Attributes:
        basis: target bone -> (4, 4) ``matrix_basis`` for every bone of :attr:`RetargetPlan.bones`.
        posed: target bone -> (4, 4) posed armature-space matrix (``PoseBone.matrix``) the basis gives.
    """

    basis: dict[str, np.ndarray]
    posed: dict[str, np.ndarray]


def nearest_rotation(M: ArrayLike) -> np.ndarray:
    """(3, 3) rotation nearest to the upper-left 3x3 of a (3, 3) / (4, 4) matrix (removes scale, float32 noise)."""
    U, _, Vt = np.linalg.svd(np.asarray(M, dtype=np.float64)[:3, :3])
    return U @ np.diag([1.0, 1.0, np.linalg.det(U @ Vt)]) @ Vt


def leg_length(subject: SubjectChain) -> float:
    """Mean of both legs' hip -> knee + knee -> ankle rest lengths, world metres."""
    arm, roles = subject.armature, subject.roles
    total = 0.0
    for s in SIDES:
        hip, knee, ankle = (arm.head(roles[f"{r}.{s}"]) for r in ("thigh", "shin", "foot"))
        total += np.linalg.norm(knee - hip) + np.linalg.norm(ankle - knee)
    return float(total / len(SIDES))


def heading_alignment(source: SubjectChain, target: SubjectChain) -> np.ndarray:
    """(3, 3) rotation about world +Z taking the source's horizontal forward to the target's."""
    angles = []
    for sub in (source, target):
        f = sub.frame.forward
        if np.hypot(f[0], f[1]) < 1e-6:
            raise RigError(f"armature '{sub.armature.name}': its rest pose faces straight up or down "
                           f"(world +Z is up)")
        angles.append(np.arctan2(f[1], f[0]))
    return exp_so3(np.array([0.0, 0.0, angles[1] - angles[0]]))


def segment_frame(subject: SubjectChain, role: str) -> np.ndarray:
    """(3, 3) world rest frame of a leg segment, columns (long axis, lateral hinge axis, their cross product)."""
    arm, roles = subject.armature, subject.roles
    if role not in ROLES[1:]:
        raise RigError(f"segment_frame: '{role}' is not a leg role")
    kind, side = role.split(".")
    hip, knee, ankle = (arm.head(roles[f"{r}.{side}"]) for r in ("thigh", "shin", "foot"))
    if kind == "thigh":
        u, v = knee - hip, subject.frames[f"shin.{side}"][0]
    elif kind == "shin":
        u, v = ankle - knee, subject.frames[f"shin.{side}"][0]
    else:
        u, v = toe_point(arm, roles[role], subject.frame.up) - ankle, subject.frames[f"foot.{side}"][0]
    u = u / np.linalg.norm(u)
    v = v - (v @ u) * u
    v = v / np.linalg.norm(v)
    return np.column_stack([u, v, np.cross(u, v)])


def _rest_match(source: SubjectChain, target: SubjectChain, Q: np.ndarray, role: str) -> np.ndarray:
    Bs, Bt = segment_frame(source, role), segment_frame(target, role)
    C = Q @ Bs @ Bt.T
    angle = np.degrees(np.arccos(np.clip((Q @ Bs[:, 0]) @ Bt[:, 0], -1.0, 1.0)))
    if angle > MAX_REST_MISMATCH_DEG:
        raise RigError(f"armatures '{source.armature.name}' and '{target.armature.name}': the rest directions of "
                       f"'{source.roles[role]}' and '{target.roles[role]}' ({role}) differ by {angle:.0f} deg "
                       f"(more than {MAX_REST_MISMATCH_DEG:.0f}); check the bone map")
    return C


def plan_retarget(source_arm: ArmatureData, source_roles: Mapping[str, str], target_arm: ArmatureData,
                  target_roles: Mapping[str, str], match_rest: bool = True) -> RetargetPlan:
    """The fixed part of a retarget from the two armatures' rest data and role -> bone maps (:func:`.roles.find_roles`).

    Raises RigError naming the armature and bone for rigs that cannot be chains, target bones that
    do not inherit the default way, or rest segments pointing in unrelated directions.
    """
    source = build_subject_chain(source_arm, source_roles)
    target = build_subject_chain(target_arm, target_roles)
    Q = heading_alignment(source, target)
    match = {"pelvis": np.eye(3)}
    for role in ROLES[1:]:
        match[role] = _rest_match(source, target, Q, role) if match_rest else np.eye(3)
    return RetargetPlan(source=source, target=target, heading=Q, rest_match=match,
                        leg_scale=leg_length(target) / leg_length(source), bones=written_bones(target))


def _source_matrix(plan: RetargetPlan, source_world: Mapping[str, ArrayLike], role: str) -> np.ndarray:
    if role not in source_world:
        raise RigError(f"retarget: no world matrix for the source's '{plan.source.roles[role]}' ({role}) bone")
    M = np.asarray(source_world[role], dtype=np.float64)
    if M.shape != (4, 4) or not np.all(np.isfinite(M)):
        raise RigError(f"retarget: the source's '{plan.source.roles[role]}' ({role}) world matrix must be a finite "
                       f"4x4 matrix, got shape {M.shape}")
    return M


def retarget_pose(plan: RetargetPlan, source_world: Mapping[str, ArrayLike],
                  root_parent_posed: ArrayLike | None = None) -> RetargetedPose:
    """The target's pose for one frame of the source.

    Args:
        plan: from :func:`plan_retarget`.
        source_world: role -> (4, 4) posed world matrix of the source's role bone
            (``matrix_world @ PoseBone.matrix``, metres, object scale included).
        root_parent_posed: (4, 4) posed armature-space matrix of the target pelvis's parent bone
            (default: its rest matrix); ignored when the pelvis has no parent.
    Raises RigError naming the role (and the source bone) whose matrix is missing or malformed.
    """
    src, tgt = plan.source, plan.target
    Q = plan.heading
    A = tgt.armature.matrix_world
    Ra = A[:3, :3] / tgt.armature.scale
    Ai = np.linalg.inv(A)
    rot: dict[str, np.ndarray] = {}
    for role in ROLES:
        M = _source_matrix(plan, source_world, role)
        D = Q @ nearest_rotation(M) @ nearest_rotation(src.armature.rest_world(src.roles[role])).T @ Q.T
        rest = tgt.armature.bone(tgt.roles[role]).rest_local[:3, :3]
        rot[tgt.roles[role]] = Ra.T @ D @ plan.rest_match[role] @ Ra @ rest
    pelvis = tgt.roles["pelvis"]
    d = _source_matrix(plan, source_world, "pelvis")[:3, 3] - src.armature.head(src.roles["pelvis"])
    pelvis_head = Ai[:3, :3] @ (tgt.armature.head(pelvis) + plan.leg_scale * (Q @ d)) + Ai[:3, 3]

    posed: dict[str, np.ndarray] = {}
    basis: dict[str, np.ndarray] = {}
    for b in plan.bones:
        offset, Pp = parent_frames(tgt.armature, b, posed, root_parent_posed)
        P = Pp @ offset  # identity basis: the bone follows its parent
        if b in rot:
            P[:3, :3] = rot[b]
        if b == pelvis:
            P[:3, 3] = pelvis_head
        posed[b] = P
        basis[b] = np.linalg.inv(offset) @ np.linalg.inv(Pp) @ P
    return RetargetedPose(basis=basis, posed=posed)


def source_rest_world(plan: RetargetPlan) -> dict[str, np.ndarray]:
    """Role -> (4, 4) world rest matrix of the source's role bones (the source standing in its rest pose)."""
    arm = plan.source.armature
    return {role: arm.rest_world(plan.source.roles[role]) for role in ROLES}


def retargeted_rest_pose(plan: RetargetPlan) -> np.ndarray:
    """(P,) the target's chain pose (its own rest frame) when the source is at rest: the constant rest offsets."""
    return pose_from_bone_matrices(plan.target, retarget_pose(plan, source_rest_world(plan)).posed)
