"""Armature bones <-> kinematic chain, without bpy.

Bones are given as plain data: name, parent name and the bone's *world* rest matrix (4, 4)
(Blender: ``armature_object.matrix_world @ bone.matrix_local``; columns = the bone's local
x, y, z axes, y along the bone, translation = the head).  Each bone is a joint at its head;
its DoFs are rotations about chosen bone-local axes (``"XYZ"``, ``"X"``, ``"XZ"``, ...) taken
in the rest pose; a bone without DoFs moves rigidly with its parent.

Going back, :func:`bone_basis_matrices` gives for every bone Blender's ``matrix_basis`` (the
pose-bone local transform relative to its rest pose) that reproduces the chain's pose:
with ``B`` the world rest matrices and ``G`` the joint transforms, Blender poses a bone as
``P_j = P_parent @ inv(B_parent) @ B_j @ basis_j`` and the chain as ``P_j = G_j @ B_j``, so
``basis_j = inv(B_j) @ inv(G_parent) @ G_j @ B_j`` (``G_parent = I`` for the root).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike

from .chain import ChainPose, Joint, KinematicChain, KinematicsError

_AXIS = {"X": 0, "Y": 1, "Z": 2}


@dataclass(frozen=True, eq=False)
class BoneRest:
    """One bone in the rest pose.

    Attributes:
        name: bone name.
        parent: parent bone name or None for the root.
        matrix: (4, 4) world rest matrix (scale is removed; the axes must be orthogonal).
    """

    name: str
    parent: str | None
    matrix: np.ndarray


def _rigid(M: ArrayLike, name: str) -> np.ndarray:
    M = np.asarray(M, dtype=np.float64)
    if M.shape != (4, 4) or not np.all(np.isfinite(M)):
        raise KinematicsError(f"bone '{name}': rest matrix must be a finite 4x4, got shape {M.shape}")
    R = M[:3, :3] / np.linalg.norm(M[:3, :3], axis=0)
    if not np.allclose(R.T @ R, np.eye(3), atol=1e-6) or np.linalg.det(R) <= 0:
        raise KinematicsError(f"bone '{name}': rest matrix axes are not orthogonal and right-handed")
    out = np.eye(4)
    out[:3, :3], out[:3, 3] = R, M[:3, 3]
    return out


def chain_from_bones(bones: Sequence[BoneRest], dofs: Mapping[str, str],
                     limits: Mapping[str, Sequence[Sequence[float]]] | None = None) -> KinematicChain:
    """Kinematic chain with a joint at every bone head.

    Args:
        bones: the bones, any order; exactly one has no parent (the root, 6-DoF free motion).
        dofs: ``{bone name: local axes}`` e.g. ``{"shin.L": "X", "thigh.L": "XYZ"}``; bones not
            listed get no rotational DoF.
        limits: ``{bone name: [(lo, hi), ...]}`` radians, one pair per listed axis.
    """
    limits = limits or {}
    names = {b.name for b in bones}
    for key in list(dofs) + list(limits):
        if key not in names:
            raise KinematicsError(f"bone '{key}' (in the DoF or limit table) is not among the bones")
    joints = []
    for b in bones:
        B = _rigid(b.matrix, b.name)
        spec = dofs.get(b.name, "")
        if any(c not in _AXIS for c in spec) or len(set(spec)) != len(spec):
            raise KinematicsError(f"bone '{b.name}': DoF axes '{spec}' must be distinct letters of X, Y, Z")
        axes = np.array([B[:3, _AXIS[c]] for c in spec]).reshape(-1, 3)
        joints.append(Joint(b.name, b.parent, B[:3, 3], axes, limits.get(b.name)))
    return KinematicChain(joints)


def bone_basis_matrices(chain: KinematicChain, fk: ChainPose, bones: Sequence[BoneRest]) -> dict[str, np.ndarray]:
    """Blender ``matrix_basis`` (4, 4) of every bone for a pose of a chain from :func:`chain_from_bones`."""
    out = {}
    for b in bones:
        B = _rigid(b.matrix, b.name)
        G = fk.joint_transforms[chain.joint_index(b.name)]
        Gp = np.eye(4) if b.parent is None else fk.joint_transforms[chain.joint_index(b.parent)]
        out[b.name] = np.linalg.inv(B) @ np.linalg.inv(Gp) @ G @ B
    return out
