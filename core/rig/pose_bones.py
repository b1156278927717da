"""Pose bones <-> chain poses: Blender's pose-bone matrices from a solved pose, and back (4x4 numpy).

Spaces and Blender's relation (default inheritance, see :class:`.armature.Bone`)::

    A        the armature object's world matrix (similarity)
    R_b      bone b's rest matrix in armature space (Bone.matrix_local)
    P_b      its posed matrix in armature space (PoseBone.matrix)
    basis_b  its local pose (PoseBone.matrix_basis):  P_b = P_parent (R_parent^-1 R_b) basis_b

A chain pose moves bone b's segment by the world motion G (rest world -> posed world), so
``P_b = A^-1 G A R_b``. Written bones: the chain bones and every bone on the paths between them
(twist bones, ``LHipJoint``: they get the identity basis, being rigid in the chain). Other bones
(spine, toes) keep their own basis and follow their parents. The pelvis's parent, if any, is taken
as given (default: at rest).
"""

from __future__ import annotations

from typing import Mapping

import numpy as np
from numpy.typing import ArrayLike

from ..kinematics.chain import ChainPose
from .errors import RigError
from .roles import ROLES
from .subject_chain import SubjectChain


def written_bones(subject: SubjectChain) -> list[str]:
    """Bones a pose sets, parents first: the pelvis, then each leg bone and the bones between it and its chain parent."""
    arm, roles = subject.armature, subject.roles
    out = [roles["pelvis"]]
    for role in ROLES[1:]:
        joint = subject.chain.joints[subject.chain.joint_index(role)]
        stop = roles[joint.parent]
        path = []
        for b in arm.ancestors(roles[role]):
            if b == stop:
                break
            path.append(b)
        for b in list(reversed(path)) + [roles[role]]:
            if b not in out:
                out.append(b)
    for b in out:
        if not arm.bone(b).default_inherit:
            raise RigError(f"armature '{arm.name}': bone '{b}' does not inherit its parent's transform the default "
                           f"way (inherit rotation, full scale, local location); DrapeCap cannot pose it")
    return out


def posed_matrices(subject: SubjectChain, fk: ChainPose, bones: list[str] | None = None) -> dict[str, np.ndarray]:
    """Bone -> (4, 4) posed armature-space matrix ``A^-1 G A R_b`` (Blender's PoseBone.matrix).

    ``G`` is the motion of the bone's segment; this is what Blender computes for bones below the
    pelvis when the written bones get :func:`bone_locals` and the others keep an identity basis.
    Bones outside the pelvis's subtree are not moved by Blender although their segment is the pelvis.
    """
    arm = subject.armature
    A, Ai = arm.matrix_world, np.linalg.inv(arm.matrix_world)
    G = subject.bone_transforms(fk)
    names = written_bones(subject) if bones is None else bones
    return {b: Ai @ G[subject.segment[b]] @ A @ arm.bone(b).rest_local for b in names}


def bone_locals(subject: SubjectChain, fk: ChainPose, root_parent_posed: ArrayLike | None = None
                ) -> dict[str, np.ndarray]:
    """Bone -> (4, 4) ``matrix_basis`` for every written bone (:func:`written_bones`), parents first.

    Args:
        fk: forward kinematics of the solved pose.
        root_parent_posed: (4, 4) posed armature-space matrix of the pelvis's parent bone (default: its rest).
    """
    P = posed_matrices(subject, fk)
    out: dict[str, np.ndarray] = {}
    for b in P:
        offset, Pp = parent_frames(subject.armature, b, P, root_parent_posed)
        out[b] = np.linalg.inv(offset) @ np.linalg.inv(Pp) @ P[b]
    return out


def parent_frames(arm, bone_name: str, posed: Mapping[str, np.ndarray], root_parent_posed: ArrayLike | None = None
                  ) -> tuple[np.ndarray, np.ndarray]:
    """(offset, parent posed): the bone's (4, 4) rest matrix relative to its parent's rest, and the parent's posed
    armature-space matrix, so that the bone's posed matrix is ``parent_posed @ offset @ matrix_basis``.

    The parent's posed matrix is its entry in ``posed``, else ``root_parent_posed`` (the posed parent of a chain
    that starts below the armature's root), else its rest. A bone without a parent: (its rest matrix, identity).
    """
    bone = arm.bone(bone_name)
    if bone.parent is None:
        return bone.rest_local, np.eye(4)
    Rp = arm.bone(bone.parent).rest_local
    if bone.parent in posed:
        Pp = posed[bone.parent]
    elif root_parent_posed is not None:
        Pp = np.asarray(root_parent_posed, dtype=np.float64)
    else:
        Pp = Rp
    return np.linalg.inv(Rp) @ bone.rest_local, Pp


def pose_from_bone_matrices(subject: SubjectChain, posed: Mapping[str, ArrayLike]) -> np.ndarray:
    """(P,) chain pose from posed armature-space matrices (PoseBone.matrix) of the role bones.

    Raises RigError naming a role bone whose matrix is missing.
    """
    arm = subject.armature
    A, Ai = arm.matrix_world, np.linalg.inv(arm.matrix_world)
    G = {}
    for role in ROLES:
        b = subject.roles[role]
        if b not in posed:
            raise RigError(f"armature '{arm.name}': no posed matrix for bone '{b}' ({role})")
        M = A @ np.asarray(posed[b], dtype=np.float64) @ np.linalg.inv(arm.bone(b).rest_local) @ Ai
        U, _, Vt = np.linalg.svd(M[:3, :3])  # float32 round-off: nearest rotation
        M[:3, :3] = U @ np.diag([1, 1, np.linalg.det(U @ Vt)]) @ Vt
        G[role] = M
    return subject.pose_from_transforms(G)
