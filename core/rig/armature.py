"""Plain rest-pose data of an armature (no bpy): bones, parents, heads/tails, rest matrices.

Spaces: ``rest_local`` is Blender's ``Bone.matrix_local`` (armature space, rigid, Y along the
bone head -> tail); ``head`` / ``tail`` are world positions (metres) = ``matrix_world`` applied
to the armature-space ones. The object's ``matrix_world`` must be a similarity (rotation, uniform
positive scale, translation): joint angles are meaningless under non-uniform scale.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Iterator, Sequence

import numpy as np
from numpy.typing import ArrayLike

from ..kinematics.twist import exp_so3
from .errors import RigError


@dataclass(frozen=True)
class Bone:
    """One bone in its rest pose.

    Attributes:
        name: bone name.
        parent: parent bone name, ``None`` for a root bone.
        head, tail: (3,) world rest positions, metres.
        rest_local: (4, 4) armature-space rest matrix (Blender ``Bone.matrix_local``).
        use_deform: whether the Armature modifier uses this bone's vertex group.
        default_inherit: the bone inherits its parent's full transform the default way
            (inherit rotation, scale 'FULL', local location, not relative parent); the
            pose write-back relation ``P = P_parent (R_parent^-1 R) basis`` needs it.
    """

    name: str
    parent: str | None
    head: np.ndarray
    tail: np.ndarray
    rest_local: np.ndarray
    use_deform: bool = True
    default_inherit: bool = True


def _orthonormalised(b: Bone, armature: str) -> Bone:
    """``b`` with its rest rotation projected onto the nearest rotation: Blender stores ``matrix_local``
    in single precision and up to ~6e-5 off orthonormal (e.g. a spread thigh under an upright parent);
    anything further off than 1e-3 is not a rest matrix and is refused."""
    M = np.asarray(b.rest_local, dtype=np.float64)
    if M.shape != (4, 4) or not np.all(np.isfinite(M)) or not np.allclose(
            M[:3, :3].T @ M[:3, :3], np.eye(3), atol=1e-3) or np.linalg.det(M[:3, :3]) <= 0:
        raise RigError(f"armature '{armature}': bone '{b.name}': rest_local must be a rigid 4x4 matrix")
    U, _, Vt = np.linalg.svd(M[:3, :3])
    out = M.copy()
    out[:3, :3] = U @ Vt
    out[3] = (0.0, 0.0, 0.0, 1.0)
    return replace(b, rest_local=out)


class ArmatureData:
    """An armature's rest data: ``bones`` by name (parents before children) and ``matrix_world``."""

    def __init__(self, name: str, bones: Sequence[Bone], matrix_world: ArrayLike | None = None) -> None:
        self.name = name
        A = np.eye(4) if matrix_world is None else np.asarray(matrix_world, dtype=np.float64)
        if A.shape != (4, 4) or not np.all(np.isfinite(A)):
            raise RigError(f"armature '{name}': matrix_world must be a finite 4x4 matrix, got shape {A.shape}")
        self.matrix_world = A
        self.scale = _uniform_scale(A, name)
        by_name: dict[str, Bone] = {}
        bones = [_orthonormalised(b, name) for b in bones]
        for b in bones:
            if b.name in by_name:
                raise RigError(f"armature '{name}': bone '{b.name}' appears twice")
            by_name[b.name] = b
        for b in bones:
            if b.parent is not None and b.parent not in by_name:
                raise RigError(f"armature '{name}': bone '{b.name}' has parent '{b.parent}' which is not a bone")
            for what in ("head", "tail"):
                v = np.asarray(getattr(b, what), dtype=np.float64)
                if v.shape != (3,) or not np.all(np.isfinite(v)):
                    raise RigError(f"armature '{name}': bone '{b.name}': {what} must be 3 finite numbers")
        self.bones: dict[str, Bone] = by_name
        self.children: dict[str, list[str]] = {n: [] for n in by_name}
        for b in bones:
            if b.parent is not None:
                self.children[b.parent].append(b.name)
        for n in by_name:  # cycle check
            self.ancestors(n)

    @classmethod
    def from_heads_tails(cls, name: str, names: Sequence[str], parents: Sequence[str | None],
                         heads: ArrayLike, tails: ArrayLike, rolls: ArrayLike | None = None,
                         matrix_world: ArrayLike | None = None, use_deform: Sequence[bool] | None = None,
                         ) -> "ArmatureData":
        """Build from armature-space (N, 3) heads / tails (metres) and (N,) rolls (rad), as Blender's edit bones."""
        H = np.asarray(heads, dtype=np.float64).reshape(-1, 3)
        T = np.asarray(tails, dtype=np.float64).reshape(-1, 3)
        n = len(names)
        if len(parents) != n or len(H) != n or len(T) != n:
            raise RigError(f"armature '{name}': {n} names but {len(parents)} parents, {len(H)} heads, {len(T)} tails")
        roll = np.zeros(n) if rolls is None else np.asarray(rolls, dtype=np.float64).reshape(-1)
        A = np.eye(4) if matrix_world is None else np.asarray(matrix_world, dtype=np.float64)
        deform = [True] * n if use_deform is None else list(use_deform)
        bones = []
        for i in range(n):
            bones.append(Bone(names[i], parents[i], _apply(A, H[i]), _apply(A, T[i]),
                              bone_rest_matrix(H[i], T[i], roll[i], where=f"armature '{name}': bone '{names[i]}'"),
                              use_deform=bool(deform[i])))
        return cls(name, bones, A)

    # ---- hierarchy ------------------------------------------------------------------------
    def __contains__(self, bone: str) -> bool:
        return bone in self.bones

    def __iter__(self) -> Iterator[str]:
        return iter(self.bones)

    @property
    def names(self) -> list[str]:
        return list(self.bones)

    def bone(self, name: str) -> Bone:
        try:
            return self.bones[name]
        except KeyError:
            raise RigError(f"armature '{self.name}' has no bone '{name}'") from None

    def ancestors(self, name: str) -> list[str]:
        """Parent, grandparent, ... of a bone (nearest first)."""
        out: list[str] = []
        p = self.bone(name).parent
        while p is not None:
            if p in out or p == name:
                raise RigError(f"armature '{self.name}': bone '{name}' has a parent cycle")
            out.append(p)
            p = self.bones[p].parent
        return out

    def is_below(self, bone: str, ancestor: str) -> bool:
        """True when ``ancestor`` is a (strict) ancestor of ``bone``."""
        return ancestor in self.ancestors(bone)

    def descendants(self, name: str) -> list[str]:
        """All bones below ``name`` (depth first)."""
        out, stack = [], list(reversed(self.children[self.bone(name).name]))
        while stack:
            n = stack.pop()
            out.append(n)
            stack.extend(reversed(self.children[n]))
        return out

    # ---- geometry ---------------------------------------------------------------------------
    def head(self, name: str) -> np.ndarray:
        """(3,) world rest head, metres."""
        return np.asarray(self.bone(name).head, dtype=np.float64)

    def tail(self, name: str) -> np.ndarray:
        """(3,) world rest tail, metres."""
        return np.asarray(self.bone(name).tail, dtype=np.float64)

    def rest_world(self, name: str) -> np.ndarray:
        """(4, 4) world rest matrix ``matrix_world @ rest_local`` (includes the object's scale)."""
        return self.matrix_world @ np.asarray(self.bone(name).rest_local, dtype=np.float64)


def _apply(A: np.ndarray, p: np.ndarray) -> np.ndarray:
    return A[:3, :3] @ p + A[:3, 3]


def _uniform_scale(A: np.ndarray, name: str) -> float:
    if not np.allclose(A[3], [0, 0, 0, 1]):
        raise RigError(f"armature '{name}': matrix_world has a projective row {A[3].tolist()}")
    M = A[:3, :3]
    s = np.linalg.norm(M, axis=0)
    if np.linalg.det(M) <= 0 or np.any(np.abs(s - s.mean()) > 1e-5 * s.mean()) \
            or not np.allclose((M / s).T @ (M / s), np.eye(3), atol=1e-5):
        raise RigError(f"armature '{name}': object transform must be a rotation with uniform positive scale, "
                       f"got scale {np.round(s, 6).tolist()} (apply scale in Blender first)")
    return float(s.mean())


def bone_rest_matrix(head: ArrayLike, tail: ArrayLike, roll: float = 0.0, where: str = "bone") -> np.ndarray:
    """(4, 4) rest matrix of a bone from its head, tail (metres) and roll (rad), as Blender computes it.

    Blender's ``vec_roll_to_mat3_normalized``: the shortest-arc rotation taking +Y to the bone
    direction (a fixed flip about Z when it is almost -Y), then the roll about the bone.
    """
    h = np.asarray(head, dtype=np.float64)
    d = np.asarray(tail, dtype=np.float64) - h
    L = np.linalg.norm(d)
    if not L > 1e-9:
        raise RigError(f"{where}: head and tail coincide (zero-length bone)")
    x, y, z = d / L
    theta, theta_alt = 1.0 + y, x * x + z * z
    if theta > 6.1e-3 or theta_alt > 2.5e-4 ** 2:
        if theta <= 6.1e-3:
            theta = theta_alt * 0.5 + theta_alt * theta_alt * 0.125
        B = np.array([[1 - x * x / theta, x, -x * z / theta],
                      [-x, y, -z],
                      [-x * z / theta, z, 1 - z * z / theta]])
    else:
        B = np.diag([-1.0, -1.0, 1.0])
    M = np.eye(4)
    M[:3, :3] = exp_so3(np.array([x, y, z]) * roll) @ B
    M[:3, 3] = h
    return M
