"""Retargeting a BVH's legs onto DrapeCap's lower-body skeleton through world-space directions.

Each subject bone's long axis (Y) is the BVH segment's world direction (hip -> knee, knee -> ankle);
the foot's is the BVH ankle's rotated neutral forward axis, so a BVH whose rest foot is pitched (CMU,
ankle above the toes) still stands flat. The medio-lateral axis (X) is the BVH joint's rotated rest
left axis, orthogonalised against Y. The pelvis takes the BVH root's world rotation. Segment lengths
are the subject's own; the root trajectory is scaled by the leg-length ratio, so the BVH's length
unit (metres, centimetres, inches, CMU's 0.45 in) cancels out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..angles import BONES, rest_frames
from ..angles.motion import Motion
from .parse import Bvh, BvhError

JOINT_CANDIDATES: dict[str, tuple[str, ...]] = {
    "pelvis": ("Hips", "hip", "Pelvis", "pelvis", "Root", "root"),
    "thigh.L": ("LeftUpLeg", "LeftHip", "LeftThigh", "lThigh", "L_Hip", "LHip"),
    "shin.L": ("LeftLeg", "LeftKnee", "LeftShin", "lShin", "L_Knee", "LKnee"),
    "foot.L": ("LeftFoot", "LeftAnkle", "lFoot", "L_Ankle", "LAnkle"),
    "thigh.R": ("RightUpLeg", "RightHip", "RightThigh", "rThigh", "R_Hip", "RHip"),
    "shin.R": ("RightLeg", "RightKnee", "RightShin", "rShin", "R_Knee", "RKnee"),
    "foot.R": ("RightFoot", "RightAnkle", "rFoot", "R_Ankle", "RAnkle"),
}

# Blender axes of the subject: left, up, forward.
_SUBJECT_LEFT, _SUBJECT_UP, _SUBJECT_FORWARD = np.eye(3)[0], np.eye(3)[2], -np.eye(3)[1]


@dataclass
class LegMap:
    """Which BVH joints drive the subject's bones, and the BVH's axes.

    Attributes:
        joints: subject bone -> BVH joint index (pelvis, thigh/shin/foot .L/.R).
        to_blender: (3, 3) rotation taking BVH vectors to the subject's Blender world axes.
        leg_length: mean rest hip-to-ankle length, BVH units.
    """

    joints: dict[str, int]
    to_blender: np.ndarray
    leg_length: float


def find_legs(bvh: Bvh) -> LegMap:
    """Map the subject's bones to BVH joints; BvhError listing what is missing for a BVH without legs."""
    joints, missing = {}, []
    for bone, names in JOINT_CANDIDATES.items():
        hit = next((bvh.names.index(n) for n in names if n in bvh.names), None)
        if hit is None:
            missing.append(f"{bone} (tried {', '.join(names)})")
        else:
            joints[bone] = hit
    if missing:
        raise BvhError(f"{bvh.path}: BVH has no usable legs; no joint found for " + "; ".join(missing))
    for side in ("L", "R"):
        chain = [joints[f"thigh.{side}"], joints[f"shin.{side}"], joints[f"foot.{side}"]]
        for parent, child in zip(chain, chain[1:]):
            if not _is_ancestor(bvh, parent, child):
                raise BvhError(f"{bvh.path}: joint {bvh.names[child]!r} is not below {bvh.names[parent]!r}")
    rest = bvh.rest_positions()
    hip_l, hip_r = rest[joints["thigh.L"]], rest[joints["thigh.R"]]
    legs = [np.linalg.norm(rest[joints[f"shin.{s}"]] - rest[joints[f"thigh.{s}"]])
            + np.linalg.norm(rest[joints[f"foot.{s}"]] - rest[joints[f"shin.{s}"]]) for s in ("L", "R")]
    up = 0.5 * (hip_l + hip_r) - 0.5 * (rest[joints["foot.L"]] + rest[joints["foot.R"]])
    up_axis = np.zeros(3)
    up_axis[np.argmax(np.abs(up))] = np.sign(up[np.argmax(np.abs(up))])
    left = hip_l - hip_r
    left -= left.dot(up_axis) * up_axis
    if np.linalg.norm(left) < 1e-9:
        raise BvhError(f"{bvh.path}: left and right hips coincide at rest; cannot tell left from right")
    left /= np.linalg.norm(left)
    forward = np.cross(left, up_axis)  # right-handed: left x up = forward (Blender: X x Z = -Y)
    A = np.stack([left, up_axis, forward], axis=1)
    B = np.stack([_SUBJECT_LEFT, _SUBJECT_UP, _SUBJECT_FORWARD], axis=1)
    return LegMap(joints=joints, to_blender=B @ A.T, leg_length=float(np.mean(legs)))


def _is_ancestor(bvh: Bvh, a: int, b: int) -> bool:
    while b >= 0:
        b = int(bvh.parents[b])
        if b == a:
            return True
    return False


def _frame(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """(F, 3) rough X and (F, 3) Y -> (F, 3, 3) rotations with columns X (orthogonalised), Y, X x Y."""
    y = y / np.linalg.norm(y, axis=1, keepdims=True)
    x = x - np.sum(x * y, axis=1, keepdims=True) * y
    x = x / np.linalg.norm(x, axis=1, keepdims=True)
    return np.stack([x, y, np.cross(x, y)], axis=2)


def retarget_legs(bvh: Bvh, leg_length_m: float, fps: float | None = None,
                  n_frames: int | None = None, center: bool = True) -> Motion:
    """The BVH's lower-body motion on the subject.

    Args:
        leg_length_m: the subject's thigh + shank length, metres (scales the root trajectory).
        fps: output frame rate (default: the BVH's); resampled by slerp.
        n_frames: keep at most this many output frames.
        center: move the trajectory's horizontal mid-range to the world origin.
    Returns:
        a Motion in Blender world axes (+Z up), metres.
    """
    legs = find_legs(bvh)
    C = legs.to_blender
    rot, pos = bvh.forward_kinematics()
    rot = np.einsum("ij,fkjl,ml->fkim", C, rot, C)  # C R C^T: rotations in Blender axes
    pos = pos @ C.T
    J = legs.joints
    rest = rest_frames()
    world: dict[str, np.ndarray] = {}
    world["pelvis"] = rot[:, J["pelvis"]] @ rest["pelvis"]
    world["spine"] = world["pelvis"].copy()
    for side in ("L", "R"):
        for bone, end in ((f"thigh.{side}", f"shin.{side}"), (f"shin.{side}", f"foot.{side}")):
            y = pos[:, J[end]] - pos[:, J[bone]]
            x = rot[:, J[bone]] @ _SUBJECT_LEFT
            world[bone] = _frame(x, y)
        foot = rot[:, J[f"foot.{side}"]]
        world[f"foot.{side}"] = _frame(foot @ _SUBJECT_LEFT, foot @ _SUBJECT_FORWARD)
    scale = leg_length_m / legs.leg_length
    mid = 0.5 * (pos[:, J["thigh.L"]] + pos[:, J["thigh.R"]]) * scale
    if center:
        mid[:, :2] -= 0.5 * (mid[:, :2].min(axis=0) + mid[:, :2].max(axis=0))
    motion = Motion(fps=bvh.fps, pelvis_position=mid, world={b: world[b] for b in BONES})
    if fps is not None or n_frames is not None:
        motion = motion.resample(fps or bvh.fps, n_frames)
    return motion
