"""Procedural motions (walk, dance, knee_up, knee_bend), BVH motions, grounding and pre-roll. Pure numpy.

Every motion is built from clinical joint angles (core.angles conventions) and a pelvis trajectory,
then grounded frame by frame so that the lowest point of the soles touches the floor (z = 0).
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np
from scipy.interpolate import PchipInterpolator
from scipy.spatial.transform import Rotation

from ..core.angles import BONES, joint_rotation, pelvis_rotation, rest_frames
from ..core.angles.motion import Motion
from ..core.bvh import BvhError, read_bvh, retarget_legs
from .anthropometry import Anthropometry
from .meshes import foot_sole_points

FPS = 60.0
PROCEDURAL = ("walk", "dance", "knee_up", "knee_bend")


class MotionError(ValueError):
    """An unknown motion name or an unusable BVH file."""


def _periodic(phase_points: list[tuple[float, float]]) -> Callable[[np.ndarray], np.ndarray]:
    """A smooth 1-periodic curve through (phase, value) points given on [0, 1] (last value = first)."""
    p = np.array([q for q, _ in phase_points])
    v = np.array([x for _, x in phase_points])
    ext_p = np.concatenate([p[:-1] - 1.0, p, p[1:] + 1.0])
    ext_v = np.concatenate([v[:-1], v, v[1:]])
    f = PchipInterpolator(ext_p, ext_v)
    return lambda phase: f(np.mod(phase, 1.0))


def _smoothstep(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3 - 2 * x)


def _assemble(t: np.ndarray, legs: dict[str, dict[str, dict[str, np.ndarray]]], yaw: np.ndarray,
              tilt: np.ndarray, lst: np.ndarray, xy: np.ndarray) -> Motion:
    """Motion from per-frame clinical angles: legs[side][joint] -> {angle name: (F,) degrees}."""
    F = t.size
    local = {"pelvis": rest_frames()["pelvis"].T @ pelvis_rotation(yaw, tilt, lst)}
    for side in ("L", "R"):
        for bone, joint in (("thigh", "hip"), ("shin", "knee"), ("foot", "ankle")):
            local[f"{bone}.{side}"] = joint_rotation(joint, side, legs[side].get(joint, {}))
    pos = np.zeros((F, 3))
    pos[:, :2] = xy
    return Motion.from_local(FPS, pos, {b: np.broadcast_to(R, (F, 3, 3)) for b, R in local.items()})


def sole_points(motion: Motion, body: Anthropometry) -> np.ndarray:
    """(F, 2K, 3) points of both feet's undersides (meshes.foot_sole_points) in world coordinates, metres."""
    j = motion.joint_positions(body.bone_lengths(), body.hip_half_width)
    local = foot_sole_points(body) @ rest_frames()["foot.L"]  # rest^T p per row: bone-local coordinates
    return np.concatenate([j[f"ankle.{side}"][:, None, :] + np.einsum("fij,kj->fki", motion.world[f"foot.{side}"], local)
                           for side in ("L", "R")], axis=1)


def ground_each_frame(motion: Motion, body: Anthropometry) -> Motion:
    """Set the pelvis height so that the lowest sole point touches z = 0 in every frame."""
    pos = motion.pelvis_position.copy()
    pos[:, 2] = 0.0
    m = Motion(motion.fps, pos, dict(motion.world))
    low = sole_points(m, body)[:, :, 2].min(axis=1)
    pos[:, 2] = -low
    return Motion(motion.fps, pos, dict(motion.world))


def walk(n: int, body: Anthropometry) -> Motion:
    """Slow straight walk toward -Y (0.6 m/s, 1.0 s gait cycle), centred on the origin."""
    t = np.arange(n) / FPS
    period, speed = 1.0, 0.6
    knee = _periodic([(0, 5), (0.14, 17), (0.38, 5), (0.6, 38), (0.72, 62), (0.88, 25), (1, 5)])
    hip = _periodic([(0, 27), (0.2, 18), (0.52, -10), (0.65, 5), (0.87, 31), (1, 27)])
    ankle = _periodic([(0, 0), (0.08, -6), (0.42, 10), (0.62, -17), (0.75, 2), (0.9, 0), (1, 0)])
    legs = {}
    for side, shift in (("L", 0.0), ("R", 0.5)):
        ph = t / period + shift
        legs[side] = {"hip": {"flexion": hip(ph), "abduction": 2.0 + 2.0 * np.cos(2 * np.pi * ph)},
                      "knee": {"flexion": knee(ph)}, "ankle": {"dorsiflexion": ankle(ph)}}
    ph = t / period
    yaw = 5.0 * np.sin(2 * np.pi * ph)
    lst = 4.0 * np.sin(4 * np.pi * ph)
    y = -speed * (t - t[-1] / 2)
    x = 0.02 * np.sin(2 * np.pi * ph)
    return ground_each_frame(_assemble(t, legs, yaw, np.full(n, 4.0), lst, np.stack([x, y], 1)), body)


def dance(n: int, body: Anthropometry) -> Motion:
    """Crossing side steps while the body turns 180 degrees over 4 s; the hips sway so the skirt swings."""
    t = np.arange(n) / FPS
    turn = 4.0  # seconds for the half turn (a 240-frame take); shorter takes show its beginning
    step = 0.8  # seconds per crossing step (the sway's period 2 * step divides the 4 s turn)
    ph = t / step
    lift = np.clip(np.sin(np.pi * np.mod(ph, 1.0)), 0, None) ** 1.5  # 0 -> 1 -> 0 within each step
    left_swings = (np.floor(ph) % 2) == 0
    legs = {}
    for side, active in (("L", left_swings), ("R", ~left_swings)):
        w = np.where(active, lift, 0.0)
        legs[side] = {"hip": {"flexion": 8 + 30 * w, "abduction": -18 * w, "internal_rotation": 10 * w},
                      "knee": {"flexion": 10 + 45 * w}, "ankle": {"dorsiflexion": -15 * w}}
    sway = np.sin(2 * np.pi * t / (2 * step))
    yaw = 180.0 * _smoothstep(t / turn) + 12 * sway
    xy = np.stack([0.10 * sway, 0.05 * np.sin(2 * np.pi * t / turn)], 1)
    return ground_each_frame(_assemble(t, legs, yaw, 5 + 3 * lift, 7.0 * sway, xy), body)


def knee_up(n: int, body: Anthropometry) -> Motion:
    """Alternating high knees (hip flexion to ~95 deg, knee to ~110 deg), standing leg straight."""
    t = np.arange(n) / FPS
    cycle = 1.4  # seconds for left + right
    ph = np.mod(t / cycle, 1.0)
    legs = {}
    for side, start in (("L", 0.0), ("R", 0.5)):
        u = np.clip((ph - start) / 0.5, 0.0, 1.0)
        w = np.sin(np.pi * u) ** 2
        legs[side] = {"hip": {"flexion": 95 * w, "abduction": 4 * w}, "knee": {"flexion": 110 * w},
                      "ankle": {"dorsiflexion": -20 * w}}
    lst = 4 * np.sin(2 * np.pi * ph)
    return ground_each_frame(_assemble(t, legs, np.zeros(n), np.full(n, 3.0), lst, np.zeros((n, 2))), body)


def knee_bend(n: int, body: Anthropometry) -> Motion:
    """Deep knee bends (knees to ~115 deg), feet planted: the pelvis moves back to keep the ankles fixed."""
    t = np.arange(n) / FPS
    period = 2.0
    k = 115.0 * np.sin(np.pi * np.mod(t / period, 1.0)) ** 2
    dors, tilt = 0.28 * k, 0.22 * k
    hip_flex = k - dors + tilt
    legs = {s: {"hip": {"flexion": hip_flex}, "knee": {"flexion": k},
                "ankle": {"dorsiflexion": dors}} for s in ("L", "R")}
    m = _assemble(t, legs, np.zeros(n), tilt, np.zeros(n), np.zeros((n, 2)))
    j = m.joint_positions(body.bone_lengths(), body.hip_half_width)
    ankle_y = 0.5 * (j["ankle.L"][:, 1] + j["ankle.R"][:, 1])
    pos = m.pelvis_position.copy()
    pos[:, 1] -= ankle_y
    return ground_each_frame(Motion(FPS, pos, dict(m.world)), body)


def bvh_motion(path: Path | str, n: int, body: Anthropometry) -> Motion:
    """A BVH file's legs on the subject at 60 fps (at most ``n`` frames), centred and grounded."""
    try:
        bvh = read_bvh(path)
        motion = retarget_legs(bvh, body.leg_length, fps=FPS, n_frames=n)
    except BvhError as exc:
        raise MotionError(str(exc)) from None
    return ground_each_frame(motion, body)


def make_motion(name: str, n: int, body: Anthropometry) -> Motion:
    """``walk`` | ``dance`` | ``knee_up`` | ``knee_bend`` | ``bvh:PATH`` -> Motion of n frames at 60 fps."""
    if n < 1:
        raise MotionError(f"need at least one frame, got {n}")
    if name.startswith("bvh:"):
        return bvh_motion(name[4:], n, body)
    builders = {"walk": walk, "dance": dance, "knee_up": knee_up, "knee_bend": knee_bend}
    if name not in builders:
        raise MotionError(f"unknown motion {name!r}; choose one of {', '.join(PROCEDURAL)} or bvh:PATH")
    return builders[name](n, body)


def with_preroll(motion: Motion, frames: int, body: Anthropometry) -> Motion:
    """``frames`` extra leading frames: rest pose standing (first third), then a smooth blend into frame 0.

    Lets the cloth settle from the rest-pose skirt before the take begins.
    """
    if frames <= 0:
        return motion
    local = motion.local_rotations()
    k = np.arange(frames)
    w = _smoothstep((k - frames / 3) / (frames / 2))
    pre_local = {b: Rotation.from_rotvec(w[:, None] * Rotation.from_matrix(local[b][0]).as_rotvec()).as_matrix()
                 for b in BONES}
    p0 = motion.pelvis_position[0]
    standing = np.array([p0[0], p0[1], body.hip_joint_height])
    pre_pos = (1 - w)[:, None] * standing + w[:, None] * p0
    pre = ground_each_frame(Motion.from_local(motion.fps, pre_pos, pre_local), body)
    pre_pos = pre.pelvis_position
    world = {b: np.concatenate([pre.world[b], motion.world[b]]) for b in BONES}
    return Motion(motion.fps, np.concatenate([pre_pos, motion.pelvis_position]), world)
