"""The body mesh skinned to the armature, bound to the subject chain (paper §2.4's joint index per vertex, blended).

Blender's Armature modifier (vertex groups, linear blending) moves a vertex by
``sum_b w_b A P_b R_b^-1 A^-1 / sum_b w_b`` over the deform bones b of its groups; with the chain's
``P_b = A^-1 G A R_b`` every term is the world motion G of b's segment, so the weights of all bones
of one segment add up on that segment's joint and :class:`..kinematics.Skin` reproduces the
modifier exactly. Groups that are not deform bones of the armature are ignored, as Blender does.
Vertices without any deform weight stay at rest in Blender; here they are bound to the pelvis.
Likewise the weights of deform bones outside the pelvis's
subtree (an Unreal ``root`` bone with weights): Blender leaves them in place when only the pelvis
and legs are posed, the chain moves them with the pelvis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kinematics.skinning import Skin
from .errors import RigError
from .roles import ROLES
from .subject_chain import SubjectChain


@dataclass(frozen=True)
class SkinnedMesh:
    """A mesh's rest-pose geometry and vertex-group weights.

    Attributes:
        name: the mesh object's name.
        vertices: (N, 3) rest-pose world positions, metres.
        triangles: (T, 3) vertex indices.
        group_names: (G,) vertex group names.
        weights: (N, G) weights, 0 where a vertex is not in a group.
    """

    name: str
    vertices: np.ndarray
    triangles: np.ndarray
    group_names: tuple[str, ...]
    weights: np.ndarray

    def __post_init__(self) -> None:
        V, W = np.asarray(self.vertices), np.asarray(self.weights)
        if V.ndim != 2 or V.shape[1] != 3:
            raise RigError(f"mesh '{self.name}': vertices must be (N, 3), got {V.shape}")
        if W.shape != (len(V), len(self.group_names)):
            raise RigError(f"mesh '{self.name}': weights must be (N, G) = ({len(V)}, {len(self.group_names)}), "
                           f"got {W.shape}")
        F = np.asarray(self.triangles)
        if F.size and (F.ndim != 2 or F.shape[1] != 3 or F.min() < 0 or F.max() >= len(V)):
            raise RigError(f"mesh '{self.name}': triangles must be (T, 3) indices into {len(V)} vertices")


def joint_weights(subject: SubjectChain, mesh: SkinnedMesh) -> np.ndarray:
    """(N, J) weights per chain joint (chain order), summed over the bones of each segment.

    Raises RigError naming the mesh when no group is a deform bone of the armature, or when no
    vertex has weight on a leg bone (the mesh is not skinned to this armature).
    """
    arm, chain = subject.armature, subject.chain
    W = np.zeros((len(mesh.vertices), chain.n_joints))
    used = []
    for g, name in enumerate(mesh.group_names):
        if name in arm and arm.bone(name).use_deform:
            W[:, chain.joint_index(subject.segment[name])] += mesh.weights[:, g]
            used.append(name)
    if not used:
        raise RigError(f"mesh '{mesh.name}' has no vertex groups named after deform bones of armature "
                       f"'{arm.name}' (groups: {list(mesh.group_names)[:20]}); is it skinned to this armature?")
    legs = [chain.joint_index(r) for r in ROLES[1:]]
    if not np.any(W[:, legs] > 0):
        raise RigError(f"mesh '{mesh.name}' has no weights for the leg bones of armature '{arm.name}' "
                       f"({', '.join(subject.roles[r] for r in ROLES[1:])}); is it skinned to this armature?")
    return W


def subject_skin(subject: SubjectChain, mesh: SkinnedMesh) -> Skin:
    """The mesh bound to the subject chain (linear blend skinning, weights normalised per vertex)."""
    W = joint_weights(subject, mesh)
    W[W.sum(axis=1) <= 0, subject.chain.joint_index("pelvis")] = 1.0
    return Skin(subject.chain, mesh.vertices, W, name=mesh.name)
