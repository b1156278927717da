"""The subject's kinematic chain from an armature's rest pose (paper §2.1: one twist per DoF).

Joints are named after the roles (:data:`.roles.ROLES`), so every rig gives the same chain layout:
``pelvis`` (root, free 6-DoF motion about its head), ``thigh.L/R`` (hip, 3 DoF), ``shin.L/R`` (knee,
1 DoF), ``foot.L/R`` (ankle, 3 DoF). Joint positions are the bones' rest heads (world, metres).

Anatomical frame (world unit vectors of the rest pose, per leg; never the bones' local axes)::

    lateral  L = hip.L - hip.R (normalised)                 long axes  T = knee - hip, S = ankle - knee,
    forward of the thigh  F = T x L (normalised)                       f = toe - ankle

DoF axes, in chain order, each oriented so that a positive angle is the anatomical direction for
both legs (the sign is chosen by testing which way the distal point moves):

    hip    0 flexion   about +-L       (+: knee forward)                 limits -30 .. 120 deg
           1 abduction about +-F       (+: knee away from the midline)   limits -30 .. 45 deg
           2 rotation  about +-T       (+: internal, front of the thigh turns medially)  -45 .. 45 deg
    knee   0 flexion about the hinge h (+: ankle backward); h = T x S when the rest knee is bent by
             at least 3 deg in a plane within 30 deg of sagittal, else L orthogonalised against S.
             Limits: the anatomical angle (rest bend + angle) in 0 .. 150 deg.
    ankle  0 flexion   about h orthogonalised against f (+: dorsiflexion, toes up)   -45 .. 45 deg
           1 adduction about +-(f x h) (+: toes turn in, towards the midline)  -45 .. 45 deg
           2 inversion about +-f       (+: the sole turns medially)      -45 .. 45 deg

The product of exponentials ``G = G_parent exp(a1 xi1) exp(a2 xi2) ...`` is an intrinsic Davenport
rotation sequence about (flexion, floating, long) axes, so angles are recovered from bone
transforms in closed form (:meth:`SubjectChain.pose_from_transforms`). Every other bone (spine,
toes, twist bones, ``LHipJoint``) belongs to the segment of its nearest chain ancestor (bones
outside the pelvis's subtree to the pelvis) and moves rigidly with it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from ..kinematics.chain import ChainPose, Joint, KinematicChain
from ..kinematics.twist import log_se3
from .armature import ArmatureData
from .errors import RigError
from .frame import BodyFrame, body_frame, toe_point
from .roles import ROLES, SIDES, find_roles

DOF_NAMES: dict[str, tuple[str, ...]] = {"thigh": ("flexion", "abduction", "rotation"), "shin": ("flexion",),
                                         "foot": ("flexion", "adduction", "inversion")}
LIMITS_DEG: dict[str, tuple[tuple[float, float], ...]] = {
    "thigh": ((-30.0, 120.0), (-30.0, 45.0), (-45.0, 45.0)),
    "shin": ((0.0, 150.0),),  # anatomical (rest bend included)
    "foot": ((-45.0, 45.0), (-45.0, 45.0), (-45.0, 45.0)),
}
KNEE_MIN_BEND_DEG = 3.0
KNEE_MAX_PLANE_DEG = 30.0
# which of the three Davenport axes (flexion, floating, long) are DoFs
_DOF_SLOTS = {"thigh": (0, 1, 2), "shin": (0,), "foot": (0, 1, 2)}


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v)
    if not n > 1e-9:
        raise RigError("degenerate rest geometry (zero-length axis)")
    return v / n


def _oriented(axis: np.ndarray, lever: np.ndarray, want: np.ndarray) -> np.ndarray:
    """``axis`` or ``-axis``: the one whose positive rotation moves ``lever``'s tip towards ``want``."""
    return axis if np.cross(axis, lever) @ want > 0 else -axis


def _ortho(v: np.ndarray, against: np.ndarray) -> np.ndarray:
    return _unit(v - (v @ against) * against)


@dataclass
class SubjectChain:
    """The chain built from an armature, with the role -> bone map and each bone's segment.

    Attributes:
        armature: the rest data it was built from.
        roles: role -> bone name.
        chain: the kinematic chain (joint names = roles).
        frame: the body frame (up, forward, left).
        frames: role -> (3, 3) rows (flexion, floating, long) Davenport axes of each non-root joint.
        knee_rest_bend: side -> rest knee flexion (rad, + = flexed).
        segment: every bone name -> the role of the chain joint that moves it.
    """

    armature: ArmatureData
    roles: dict[str, str]
    chain: KinematicChain
    frame: BodyFrame
    frames: dict[str, np.ndarray]
    knee_rest_bend: dict[str, float]
    segment: dict[str, str]

    def angle_index(self, role: str, dof: str) -> int:
        """Index in the pose vector of e.g. ``("shin.L", "flexion")``."""
        names = DOF_NAMES[role.split(".")[0]]
        if dof not in names:
            raise RigError(f"joint '{role}' has no DoF '{dof}' (has {names})")
        return self.chain.layout.index(f"{role}:{names.index(dof)}")

    def bone_transforms(self, fk: ChainPose) -> dict[str, np.ndarray]:
        """Role -> (4, 4) world motion G (rest world -> posed world) of its segment."""
        return {r: fk.joint_transforms[self.chain.joint_index(r)] for r in ROLES}

    def pose_from_transforms(self, G: Mapping[str, ArrayLike]) -> np.ndarray:
        """(P,) pose vector from role -> (4, 4) world motions of the segments (inverse of forward kinematics).

        Each joint's rotation relative to its parent segment is decomposed into its Davenport
        angles; a component the joint cannot represent (e.g. knee abduction) is dropped.
        """
        missing = [r for r in ROLES if r not in G]
        if missing:
            raise RigError(f"pose_from_transforms: missing transforms for roles {missing}")
        Gm = {r: np.asarray(G[r], dtype=np.float64) for r in ROLES}
        x = self.chain.rest_pose()
        x[:6] = log_se3(Gm["pelvis"])
        for j in self.chain.joints[1:]:
            kind = j.name.split(".")[0]
            R = Gm[j.parent][:3, :3].T @ Gm[j.name][:3, :3]
            abc = Rotation.from_matrix(R).as_davenport(self.frames[j.name], "intrinsic")
            first = self.chain.layout.index(f"{j.name}:0")
            x[first:first + len(_DOF_SLOTS[kind])] = abc[list(_DOF_SLOTS[kind])]
        return x


def _joint_frames(arm: ArmatureData, roles: Mapping[str, str], frame: BodyFrame
                  ) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray], dict[str, float]]:
    """Role -> (3, 3) Davenport axes, role -> (k, 3) DoF axes, side -> rest knee bend (rad)."""
    hip = {s: arm.head(roles[f"thigh.{s}"]) for s in SIDES}
    L = _unit(hip["L"] - hip["R"])
    frames, dofs, bend = {}, {}, {}
    for s in SIDES:
        out = L if s == "L" else -L  # lateral = away from the midline
        knee, ankle = arm.head(roles[f"shin.{s}"]), arm.head(roles[f"foot.{s}"])
        toe = toe_point(arm, roles[f"foot.{s}"], frame.up)
        for (ra, a), (rb, b) in (((f"thigh.{s}", hip[s]), (f"shin.{s}", knee)), ((f"shin.{s}", knee), (f"foot.{s}", ankle)),
                                 ((f"foot.{s}", ankle), ("toe", toe))):
            if np.linalg.norm(b - a) < 1e-6:
                raise RigError(f"armature '{arm.name}': the joints at the heads of '{roles[ra]}' ({ra}) and "
                               f"{'its toe' if rb == 'toe' else repr(roles[rb]) + f' ({rb})'} coincide in the rest pose")
        T, S, f = _unit(knee - hip[s]), _unit(ankle - knee), _unit(toe - ankle)
        # hip: flexion (knee forward), abduction (knee outward), internal rotation (front turns medially)
        a1 = _oriented(L, T, frame.forward)
        a2 = _oriented(_unit(np.cross(T, L)), T, out)
        a3 = _oriented(T, frame.forward, -out)
        frames[f"thigh.{s}"] = np.array([a1, a2, a3])
        # knee hinge: from the rest bend when it is clearly sagittal, else lateral orthogonalised to the shin
        n = np.cross(T, S)
        sin_bend = np.linalg.norm(n)
        if (sin_bend >= np.sin(np.radians(KNEE_MIN_BEND_DEG))
                and abs(n @ L) / sin_bend >= np.cos(np.radians(KNEE_MAX_PLANE_DEG))):
            h = n / sin_bend
        else:
            h = _ortho(L, S)
        h = _oriented(h, S, -frame.forward)  # + flexion: ankle backward
        k3 = _ortho(S, h)
        frames[f"shin.{s}"] = np.array([h, np.cross(k3, h), k3])
        bend[s] = float(np.arctan2(np.cross(T, S) @ h, T @ S))
        # ankle: dorsiflexion (toes up) about the hinge orthogonalised against the foot, adduction (toes in) about
        # the floating axis, inversion about the foot
        fa1 = _oriented(_ortho(h, f), f, frame.up)
        fa3 = _oriented(f, -frame.up, -out)
        fa2 = _oriented(np.cross(fa3, fa1), f, -out)  # + adduction: toes in
        frames[f"foot.{s}"] = np.array([fa1, fa2, fa3])
    for role, F in frames.items():
        dofs[role] = F[list(_DOF_SLOTS[role.split(".")[0]])]
    return frames, dofs, bend


def _segments(arm: ArmatureData, roles: Mapping[str, str]) -> dict[str, str]:
    by_bone = {b: r for r, b in roles.items()}
    seg = {}
    for name in arm.names:
        seg[name] = next((by_bone[b] for b in [name] + arm.ancestors(name) if b in by_bone), "pelvis")
    return seg


def build_subject_chain(arm: ArmatureData, roles: Mapping[str, str] | None = None,
                        bone_map: Mapping[str, str] | None = None) -> SubjectChain:
    """The subject chain of an armature.

    Args:
        arm: rest data.
        roles: role -> bone (from :func:`find_roles`); detected (with ``bone_map``) when omitted.
        bone_map: explicit partial/complete role -> bone map used for detection.
    """
    roles = dict(roles) if roles is not None else find_roles(arm, bone_map)
    frame = body_frame(arm, roles)
    frames, dofs, bend = _joint_frames(arm, roles, frame)
    joints = [Joint("pelvis", None, arm.head(roles["pelvis"]))]
    for s in SIDES:
        for r, parent in (("thigh", "pelvis"), ("shin", f"thigh.{s}"), ("foot", f"shin.{s}")):
            role = f"{r}.{s}"
            lim = np.radians(np.array(LIMITS_DEG[r]))
            if r == "shin":
                lim = lim - bend[s]
                lim[0, 0] = min(lim[0, 0], 0.0)
            joints.append(Joint(role, parent, arm.head(roles[role]), dofs[role], lim))
    return SubjectChain(armature=arm, roles=roles, chain=KinematicChain(joints), frame=frame, frames=frames,
                        knee_rest_bend=bend, segment=_segments(arm, roles))
