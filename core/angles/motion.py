"""A lower-body motion as bone world rotations, and its conversion to pose-bone (rest-relative) rotations.

Bones and rest frames are those of :mod:`.joints`; the hierarchy is :data:`PARENTS`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from .joints import BONES, rest_frames

PARENTS: dict[str, str | None] = {"pelvis": None, "spine": "pelvis",
                                  "thigh.L": "pelvis", "shin.L": "thigh.L", "foot.L": "shin.L",
                                  "thigh.R": "pelvis", "shin.R": "thigh.R", "foot.R": "shin.R"}


@dataclass
class Motion:
    """Per-frame pose of the subject's skeleton.

    Attributes:
        fps: frames per second.
        pelvis_position: (F, 3) world position of the pelvis bone's head (mid-hips), metres.
        world: bone name -> (F, 3, 3) world rotation (columns = bone X, Y, Z; see core.angles.joints)
            for every bone of :data:`BONES`.
    """

    fps: float
    pelvis_position: np.ndarray
    world: dict[str, np.ndarray]

    def __post_init__(self) -> None:
        self.pelvis_position = np.asarray(self.pelvis_position, dtype=np.float64).reshape(-1, 3)
        F = self.pelvis_position.shape[0]
        missing = [b for b in BONES if b not in self.world]
        if missing:
            raise KeyError(f"motion lacks world rotations for bones {missing}")
        for b in BONES:
            self.world[b] = np.asarray(self.world[b], dtype=np.float64).reshape(F, 3, 3)

    @property
    def n_frames(self) -> int:
        return int(self.pelvis_position.shape[0])

    def local_rotations(self) -> dict[str, np.ndarray]:
        """Bone -> (F, 3, 3) rotation relative to rest in the bone's own frame (Blender's matrix_basis).

        Root: ``world = basis_rest @ local``; child: ``world = parent_world @ parent_rest^T @ rest @ local``.
        """
        rest = rest_frames()
        out = {}
        for b in BONES:
            p = PARENTS[b]
            base = rest[b] if p is None else self.world[p] @ rest[p].T @ rest[b]
            out[b] = np.swapaxes(base, -1, -2) @ self.world[b]
        return out

    @classmethod
    def from_local(cls, fps: float, pelvis_position: np.ndarray, local: dict[str, np.ndarray]) -> "Motion":
        """Inverse of :meth:`local_rotations`: forward kinematics of rest-relative rotations (F, 3, 3)."""
        rest = rest_frames()
        world: dict[str, np.ndarray] = {}
        for b in BONES:  # parents come first in BONES
            p = PARENTS[b]
            base = rest[b] if p is None else world[p] @ rest[p].T @ rest[b]
            world[b] = base @ np.asarray(local.get(b, np.eye(3)), dtype=np.float64)
        F = np.asarray(pelvis_position).reshape(-1, 3).shape[0]
        world = {b: np.broadcast_to(R, (F, 3, 3)).copy() for b, R in world.items()}
        return cls(fps=fps, pelvis_position=pelvis_position, world=world)

    def resample(self, fps: float, n_frames: int | None = None) -> "Motion":
        """Resampled at ``fps`` from time 0 (rotations by slerp, positions linearly)."""
        t_in = np.arange(self.n_frames) / self.fps
        n = int(np.floor(t_in[-1] * fps + 1e-9)) + 1
        if n_frames is not None:
            n = min(n, int(n_frames))
        t_out = np.arange(n) / fps
        pos = np.stack([np.interp(t_out, t_in, self.pelvis_position[:, k]) for k in range(3)], axis=1)
        world = {b: Slerp(t_in, Rotation.from_matrix(R))(t_out).as_matrix() for b, R in self.world.items()}
        return Motion(fps=fps, pelvis_position=pos, world=world)

    def joint_positions(self, lengths: dict[str, float], hip_half_width: float) -> dict[str, np.ndarray]:
        """(F, 3) world positions of hips, knees, ankles and toes ('hip.L', 'knee.L', 'ankle.L', 'toe.L', ...).

        Args:
            lengths: bone -> length in metres for thigh.L/R, shin.L/R, foot.L/R.
            hip_half_width: distance from the pelvis head to each hip joint along the pelvis X axis, metres.
        """
        out = {}
        for side, sign in (("L", 1.0), ("R", -1.0)):
            hip = self.pelvis_position + sign * hip_half_width * self.world["pelvis"][:, :, 0]
            knee = hip + lengths[f"thigh.{side}"] * self.world[f"thigh.{side}"][:, :, 1]
            ankle = knee + lengths[f"shin.{side}"] * self.world[f"shin.{side}"][:, :, 1]
            toe = ankle + lengths[f"foot.{side}"] * self.world[f"foot.{side}"][:, :, 1]
            out.update({f"hip.{side}": hip, f"knee.{side}": knee, f"ankle.{side}": ankle, f"toe.{side}": toe})
        return out
