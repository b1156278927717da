"""Lower-body joint angles from bone world matrices: the one definition of DrapeCap's conventions.

World: Blender's, metres, +Z up; in the rest pose the subject faces -Y and its left side is +X.

Bone frames (the columns of a bone's 3x3 world rotation, as Blender's ``pose_bone.matrix``):
    X  medio-lateral axis pointing to the subject's LEFT (for both legs);
    Y  along the bone, head -> tail;
    Z  = X x Y.
Rest pose (every angle 0): pelvis Y up (+Z world), thigh and shin Y down (-Z), foot Y forward (-Y).

Each joint's rotation is ``R = (R_parent N)^T R_child`` with ``N`` the neutral offset (the pelvis frame
turned 180 deg about X for the hips, the shin frame turned -90 deg about X for the ankles, identity
for the knees), decomposed as intrinsic Cardan angles ``R = Rx(a) Rz(b) Ry(c)``: ``a`` about the
parent's medio-lateral axis (flexion), ``c`` about the child's long axis (axial rotation), ``b`` about
the floating axis between them. Clinical signs (degrees):
    hip_flexion = -a (thigh forward), hip_abduction = -b left / +b right (foot away from the midline),
    hip_internal_rotation = +c left / -c right (front of the thigh turns medially);
    knee_flexion = +a (shank backward; the knee's hinge axis is the thigh's/shin's local X),
    knee_adduction = +b left / -b right (varus), knee_internal_rotation = +c left / -c right;
    ankle_dorsiflexion = -a (toes up), ankle_adduction = +b left / -b right (toes in),
    ankle_inversion = -c left / +c right (sole turns medially).
Pelvis: the world rotation from rest ``W = R_pelvis R_pelvis_rest^T = Rz(yaw) Rx(tilt) Ry(list)``:
    pelvis_yaw (counter-clockwise seen from above; 0 = facing -Y), pelvis_tilt (+ = anterior tilt,
    top forward), pelvis_list (+ = left side down); pelvis_x/y/z = the pelvis bone's head (the midpoint
    of the hip joints), metres.
"""

from __future__ import annotations

from typing import Literal, Mapping

import numpy as np

LegSide = Literal["L", "R"]
BONES: tuple[str, ...] = ("pelvis", "spine", "thigh.L", "shin.L", "foot.L", "thigh.R", "shin.R", "foot.R")

_UP_FRAME = np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]])  # X left, Y up (+Z), Z = X x Y = -Y world
_DOWN_FRAME = np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]])  # X left, Y down, Z = +Y world (backward)
_FORWARD_FRAME = np.array([[1.0, 0, 0], [0, -1, 0], [0, 0, -1]])  # X left, Y forward (-Y), Z down
NEUTRAL_HIP = np.diag([1.0, -1.0, -1.0])  # pelvis frame -> the thigh's neutral frame
NEUTRAL_ANKLE = np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]])  # Rx(-90 deg): shin frame -> foot's neutral

LEG_JOINTS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("hip", ("flexion", "abduction", "internal_rotation")),
    ("knee", ("flexion", "adduction", "internal_rotation")),
    ("ankle", ("dorsiflexion", "adduction", "inversion")),
)
PELVIS_COLUMNS: tuple[str, ...] = ("pelvis_x", "pelvis_y", "pelvis_z", "pelvis_yaw", "pelvis_tilt", "pelvis_list")
ANGLE_COLUMNS: tuple[str, ...] = PELVIS_COLUMNS + tuple(
    f"{joint}_{name}_{side}" for side in ("L", "R") for joint, names in LEG_JOINTS for name in names)


def rest_frames() -> dict[str, np.ndarray]:
    """(3, 3) rest-pose world rotation of every bone in :data:`BONES` (columns X, Y, Z as above)."""
    frames = {"pelvis": _UP_FRAME, "spine": _UP_FRAME}
    for side in ("L", "R"):
        frames[f"thigh.{side}"] = _DOWN_FRAME
        frames[f"shin.{side}"] = _DOWN_FRAME
        frames[f"foot.{side}"] = _FORWARD_FRAME
    return {k: v.copy() for k, v in frames.items()}


def _rotation(M: np.ndarray) -> np.ndarray:
    """(..., 4, 4) or (..., 3, 3) matrices -> (..., 3, 3) rotations (columns normalised)."""
    M = np.asarray(M, dtype=np.float64)
    if M.shape[-2:] not in ((4, 4), (3, 3)):
        raise ValueError(f"expected (..., 4, 4) or (..., 3, 3) matrices, got shape {M.shape}")
    R = M[..., :3, :3]
    return R / np.linalg.norm(R, axis=-2, keepdims=True)


def cardan_xzy(R: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotations -> (..., 3) radians (a, b, c) with ``R = Rx(a) Rz(b) Ry(c)``."""
    R = np.asarray(R, dtype=np.float64)
    a = np.arctan2(R[..., 2, 1], R[..., 1, 1])
    b = np.arctan2(-R[..., 0, 1], np.hypot(R[..., 0, 0], R[..., 0, 2]))
    c = np.arctan2(R[..., 0, 2], R[..., 0, 0])
    return np.stack([a, b, c], axis=-1)


def _joint(parent: np.ndarray, child: np.ndarray, neutral: np.ndarray) -> np.ndarray:
    Rp = _rotation(parent) @ neutral
    return np.degrees(cardan_xzy(np.swapaxes(Rp, -1, -2) @ _rotation(child)))


def _side_sign(side: LegSide) -> float:
    if side not in ("L", "R"):
        raise ValueError(f"leg side must be 'L' or 'R', got {side!r}")
    return 1.0 if side == "L" else -1.0


def hip_angles(pelvis: np.ndarray, thigh: np.ndarray, side: LegSide) -> dict[str, np.ndarray]:
    """Hip flexion / abduction / internal rotation (degrees, shape (...)) from (..., 4, 4) world matrices."""
    s = _side_sign(side)
    a, b, c = np.moveaxis(_joint(pelvis, thigh, NEUTRAL_HIP), -1, 0)
    return {"flexion": -a, "abduction": -s * b, "internal_rotation": s * c}


def knee_angles(thigh: np.ndarray, shin: np.ndarray, side: LegSide) -> dict[str, np.ndarray]:
    """Knee flexion / adduction (varus) / internal rotation (degrees) from (..., 4, 4) world matrices."""
    s = _side_sign(side)
    a, b, c = np.moveaxis(_joint(thigh, shin, np.eye(3)), -1, 0)
    return {"flexion": a, "adduction": s * b, "internal_rotation": s * c}


def ankle_angles(shin: np.ndarray, foot: np.ndarray, side: LegSide) -> dict[str, np.ndarray]:
    """Ankle dorsiflexion / adduction / inversion (degrees) from (..., 4, 4) world matrices."""
    s = _side_sign(side)
    a, b, c = np.moveaxis(_joint(shin, foot, NEUTRAL_ANKLE), -1, 0)
    return {"dorsiflexion": -a, "adduction": s * b, "inversion": -s * c}


def pelvis_angles(pelvis: np.ndarray) -> dict[str, np.ndarray]:
    """Pelvis position (metres) and yaw / tilt / list (degrees) from (..., 4, 4) world matrices."""
    M = np.asarray(pelvis, dtype=np.float64)
    if M.shape[-2:] != (4, 4):
        raise ValueError(f"pelvis: expected (..., 4, 4) world matrices, got shape {M.shape}")
    W = _rotation(M) @ _UP_FRAME.T
    yaw = np.arctan2(-W[..., 0, 1], W[..., 1, 1])
    tilt = np.arctan2(W[..., 2, 1], np.hypot(W[..., 2, 0], W[..., 2, 2]))
    lst = np.arctan2(-W[..., 2, 0], W[..., 2, 2])
    return {"pelvis_x": M[..., 0, 3], "pelvis_y": M[..., 1, 3], "pelvis_z": M[..., 2, 3],
            "pelvis_yaw": np.degrees(yaw), "pelvis_tilt": np.degrees(tilt), "pelvis_list": np.degrees(lst)}


def axis_rotation(axis: int, angle: np.ndarray) -> np.ndarray:
    """(...) radians -> (..., 3, 3) right-handed rotation about the coordinate axis 0 (X), 1 (Y) or 2 (Z)."""
    angle = np.asarray(angle, dtype=np.float64)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R = np.zeros(angle.shape + (3, 3))
    R[..., axis, axis] = 1.0
    R[..., i, i] = R[..., j, j] = np.cos(angle)
    R[..., j, i] = np.sin(angle)
    R[..., i, j] = -np.sin(angle)
    return R


def rotation_xzy(abc: np.ndarray) -> np.ndarray:
    """(..., 3) radians (a, b, c) -> (..., 3, 3) ``Rx(a) Rz(b) Ry(c)`` (inverse of :func:`cardan_xzy`)."""
    abc = np.asarray(abc, dtype=np.float64)
    return axis_rotation(0, abc[..., 0]) @ axis_rotation(2, abc[..., 1]) @ axis_rotation(1, abc[..., 2])


def joint_rotation(joint: str, side: LegSide, values: Mapping[str, np.ndarray]) -> np.ndarray:
    """Inverse of hip/knee/ankle_angles: clinical angles (degrees) -> (..., 3, 3) joint rotation.

    The result is ``(R_parent N)^T R_child``: with bones at the rest frames of :func:`rest_frames`,
    this is the child's pose-bone rotation relative to its rest (Blender's ``matrix_basis``).
    Missing angle names count as 0.
    """
    s = _side_sign(side)
    names = dict(LEG_JOINTS).get(joint)
    if names is None:
        raise ValueError(f"unknown joint {joint!r}; expected one of {[j for j, _ in LEG_JOINTS]}")
    unknown = set(values) - set(names)
    if unknown:
        raise ValueError(f"{joint}: unknown angle names {sorted(unknown)}; expected {names}")
    v = [np.asarray(values.get(n, 0.0), dtype=np.float64) for n in names]
    v = np.broadcast_arrays(*v)
    if joint == "hip":
        abc = (-v[0], -s * v[1], s * v[2])
    elif joint == "knee":
        abc = (v[0], s * v[1], s * v[2])
    else:
        abc = (-v[0], s * v[1], -s * v[2])
    return rotation_xzy(np.radians(np.stack(abc, axis=-1)))


def pelvis_rotation(yaw: np.ndarray, tilt: np.ndarray, lst: np.ndarray) -> np.ndarray:
    """Degrees -> (..., 3, 3) pelvis world rotation ``R_pelvis = Rz(yaw) Rx(tilt) Ry(list) R_pelvis_rest``."""
    y, t, l = (np.radians(np.asarray(v, dtype=np.float64)) for v in np.broadcast_arrays(yaw, tilt, lst))
    return axis_rotation(2, y) @ axis_rotation(0, t) @ axis_rotation(1, l) @ _UP_FRAME


def body_angles(world: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Every column of :data:`ANGLE_COLUMNS` from bone world matrices.

    Args:
        world: bone name -> (..., 4, 4) world matrix (metres) for pelvis, thigh/shin/foot .L and .R.
    Returns:
        column name -> (...) values (metres for pelvis_x/y/z, degrees otherwise), in ANGLE_COLUMNS order.
    """
    missing = [b for b in BONES if b != "spine" and b not in world]
    if missing:
        raise KeyError(f"body_angles: missing bone matrices for {', '.join(missing)}")
    out: dict[str, np.ndarray] = dict(pelvis_angles(world["pelvis"]))
    for side in ("L", "R"):
        pairs = {"hip": hip_angles(world["pelvis"], world[f"thigh.{side}"], side),
                 "knee": knee_angles(world[f"thigh.{side}"], world[f"shin.{side}"], side),
                 "ankle": ankle_angles(world[f"shin.{side}"], world[f"foot.{side}"], side)}
        for joint, names in LEG_JOINTS:
            for name in names:
                out[f"{joint}_{name}_{side}"] = pairs[joint][name]
    return {k: out[k] for k in ANGLE_COLUMNS}
