"""A small synthetic lower body (pelvis + legs) for the tests (not part of the add-on).

Blender conventions as the subject rig: +Z up, the subject faces -Y, ``.L`` on +X; metres.
Joint names are the bones they move: ``pelvis`` (root), ``thigh.L`` (hip, 3 DoF about world
x, y, z), ``shin.L`` (knee, 1 DoF about x: positive flexes the knee, the foot moves to +Y),
``foot.L`` (ankle, 2 DoF about x then z).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from drapecap.core.kinematics.chain import Joint, KinematicChain

Segment = tuple[np.ndarray, np.ndarray, float]  # start (3,), end (3,), radius (m)

_X, _Y, _Z = np.eye(3)


def lower_body(sides: Sequence[str] = ("L", "R"), pelvis_height: float = 1.0, hip_half_width: float = 0.1,
               thigh: float = 0.4, shank: float = 0.4, foot: float = 0.15) -> tuple[KinematicChain, dict[str, Segment]]:
    """Chain and per-joint body segments of a pelvis with the given legs.

    Returns:
        the chain and ``{joint name: (start, end, radius)}`` capsule axes of the body part each
        joint drives (the pelvis segment spans the hips).
    """
    top = np.array([0.0, 0.0, pelvis_height])
    joints = [Joint("pelvis", None, top)]
    segments: dict[str, Segment] = {}
    hips = []
    for side in sides:
        sx = hip_half_width if side == "L" else -hip_half_width
        hip = top + [sx, 0.0, -0.1]
        knee = hip - [0.0, 0.0, thigh]
        ankle = knee - [0.0, 0.0, shank]
        toe = ankle + [0.0, -foot, -0.05]
        hips.append(hip)
        joints += [
            Joint(f"thigh.{side}", "pelvis", hip, [_X, _Y, _Z], [[-2.2, 0.6], [-0.8, 0.8], [-0.9, 0.9]]),
            Joint(f"shin.{side}", f"thigh.{side}", knee, [_X], [[0.0, 2.6]]),
            Joint(f"foot.{side}", f"shin.{side}", ankle, [_X, _Z], [[-0.8, 0.8], [-0.5, 0.5]]),
        ]
        segments[f"thigh.{side}"] = (hip, knee, 0.07)
        segments[f"shin.{side}"] = (knee, ankle, 0.05)
        segments[f"foot.{side}"] = (ankle, toe, 0.04)
    a, b = (hips[0], hips[-1]) if len(hips) > 1 else (top - [0.1, 0, 0.05], top + [0.1, 0, -0.05])
    segments["pelvis"] = (a, b, 0.12)
    return KinematicChain(joints), segments


def segment_points(chain: KinematicChain, segments: dict[str, Segment], per_segment: int, seed: int = 0,
                   blend_length: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Random points on the capsule surfaces and their skinning weights.

    Args:
        per_segment: points per segment.
        blend_length: within this distance (m) from a segment's start its points blend linearly
            with the parent joint (0: one joint per point, as in the paper).
    Returns:
        V (N, 3) rest positions, metres; W (N, J) weights in chain order.
    """
    rng = np.random.default_rng(seed)
    V, W = [], []
    for name, (a, b, r) in segments.items():
        j = chain.joint_index(name)
        axis = b - a
        L = np.linalg.norm(axis)
        u = axis / L
        e1 = np.cross(u, _Z if abs(u @ _Z) < 0.9 else _X)
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(u, e1)
        s = rng.uniform(0, L, per_segment)
        phi = rng.uniform(0, 2 * np.pi, per_segment)
        V.append(a + s[:, None] * u + r * (np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2))
        w = np.zeros((per_segment, chain.n_joints))
        parent = chain.parent_index[j]
        if blend_length > 0 and parent >= 0:
            wj = np.clip(0.5 + 0.5 * s / blend_length, 0.0, 1.0)
            w[:, j], w[:, parent] = wj, 1 - wj
        else:
            w[:, j] = 1.0
        W.append(w)
    return np.concatenate(V), np.concatenate(W)
