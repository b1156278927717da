"""The four-camera ring around the capture volume, fitted so the subject stays in every view. Pure numpy.

Layout "ring", like the paper's set-up: cameras at the four diagonals (radius >= 3 m), heights 1.0-1.5 m, aimed
at the hips; intrinsics plausible for a 640x480 machine-vision camera (fx ~ 650-680 px, square pixels,
principal point a few pixels off centre), scaled with the image size. Layout "high", for re-measuring on a
rig no tuning saw: irregular azimuths (gaps of 75-110 deg), cameras 2.2-2.6 m high looking down at the hips,
wider and unequal lenses (fx 545-700 px) with about twice the ring's barrel distortion. Layout "low", for
re-measuring on a third rig: cameras 0.55-0.9 m high (at and below the hips, so they see up under the hem) at
irregular azimuths (gaps of 70-100 deg), wide unequal lenses (fx 450-520 px), three times the ring's barrel
distortion and a little tangential (decentring) distortion, principal points 6-9 px off centre.
"""

from __future__ import annotations

import numpy as np

from ..core.angles import BONES, rest_frames
from ..core.angles.motion import Motion
from ..core.camera import Camera, look_at
from .anthropometry import Anthropometry

# Per camera: azimuth (deg, from +X counter-clockwise), height (m), fx at 640 px width, principal point
# offset (px at 640), OpenCV distortion (k1, k2, p1, p2).
RING = (
    (-45.0, 1.15, 662.0, (4.2, -3.1), (-0.07, 0.012, 0.0, 0.0)),
    (45.0, 1.40, 676.0, (-3.6, 2.4), (-0.06, 0.010, 0.0, 0.0)),
    (135.0, 1.05, 655.0, (2.9, 3.8), (-0.08, 0.015, 0.0, 0.0)),
    (-135.0, 1.30, 668.0, (-4.4, -2.2), (-0.05, 0.008, 0.0, 0.0)),
)
HIGH = (
    (10.0, 2.45, 560.0, (-6.0, 4.0), (-0.16, 0.035, 0.0, 0.0)),
    (95.0, 2.20, 610.0, (5.5, -2.5), (-0.14, 0.028, 0.0, 0.0)),
    (185.0, 2.60, 545.0, (3.0, 6.0), (-0.18, 0.040, 0.0, 0.0)),
    (260.0, 2.30, 700.0, (-4.0, -5.0), (-0.12, 0.022, 0.0, 0.0)),
)
LOW = (
    (30.0, 0.55, 470.0, (8.0, -6.0), (-0.24, 0.050, 0.0015, -0.0010)),
    (100.0, 0.80, 520.0, (-7.0, 5.0), (-0.20, 0.040, -0.0010, 0.0012)),
    (200.0, 0.65, 450.0, (6.0, 7.0), (-0.26, 0.060, 0.0008, 0.0015)),
    (290.0, 0.90, 500.0, (-9.0, -4.0), (-0.22, 0.045, -0.0012, -0.0008)),
)
LAYOUTS = {"ring": RING, "high": HIGH, "low": LOW}
MIN_RADIUS = 3.0
MAX_RADIUS = 9.0


def ring_cameras(radius: float, size: tuple[int, int], target: np.ndarray, distortion: bool = False,
                 center_xy: np.ndarray = np.zeros(2), layout: str = "ring") -> list[Camera]:
    """Four cameras ``cam_01``..``cam_04`` of ``layout`` (a key of LAYOUTS) on a ring of ``radius`` metres around
    ``center_xy``, aimed at ``target``."""
    w, h = size
    s = w / 640.0
    cams = []
    for i, (az, height, fx, (dx, dy), coefficients) in enumerate(layout_table(layout)):
        a = np.radians(az)
        eye = np.array([center_xy[0] + radius * np.cos(a), center_xy[1] + radius * np.sin(a), height])
        R, t = look_at(eye, target)
        K = np.array([[fx * s, 0, (w - 1) / 2 + dx * s], [0, fx * s, (h - 1) / 2 + dy * s], [0, 0, 1.0]])
        dist = np.array([*coefficients, 0.0]) if distortion else np.zeros(0)
        cams.append(Camera(name=f"cam_{i + 1:02d}", K=K, dist=dist, R=R, t=t, size=(w, h)))
    return cams


def layout_table(layout: str) -> tuple:
    """Per-camera rows of ``layout``; ValueError naming the choices for an unknown one."""
    try:
        return LAYOUTS[layout]
    except KeyError:
        raise ValueError(f"unknown camera layout {layout!r}; choose one of {', '.join(LAYOUTS)}") from None


def subject_points(motion: Motion, body: Anthropometry, rest_points: np.ndarray,
                   rest_bones: list[str]) -> np.ndarray:
    """(F, N, 3) world positions of rest points rigidly attached to bones (a cheap stand-in for skinning)."""
    lengths = body.bone_lengths()
    joints = motion.joint_positions(lengths, body.hip_half_width)
    heads = {"pelvis": motion.pelvis_position,
             "spine": motion.pelvis_position + 0.10 * body.height / 1.68 * motion.world["pelvis"][:, :, 1]}
    for side in ("L", "R"):
        heads[f"thigh.{side}"] = joints[f"hip.{side}"]
        heads[f"shin.{side}"] = joints[f"knee.{side}"]
        heads[f"foot.{side}"] = joints[f"ankle.{side}"]
    rest = rest_frames()
    rest_heads = {b: h for b, (h, _t, _p) in body.bones().items()}
    out = np.empty((motion.n_frames, len(rest_points), 3))
    bones = np.asarray(rest_bones)
    for b in BONES:
        sel = bones == b
        if np.any(sel):
            local = (rest_points[sel] - rest_heads[b]) @ rest[b]  # rest^T (p - head) per row
            out[:, sel] = heads[b][:, None, :] + np.einsum("fij,nj->fni", motion.world[b], local)
    return out


def fit_ring(points: np.ndarray, size: tuple[int, int], target_z: float, margin: float = 0.06,
             layout: str = "ring") -> tuple[float, np.ndarray]:
    """Smallest ring radius (0.1 m steps, >= MIN_RADIUS) keeping every point inside every view of ``layout``.

    Args:
        points: (F, N, 3) subject points over the take (metres).
        margin: fraction of the image size kept free at each border.
    Returns:
        (radius, target (3,)): the ring is centred on the points' horizontal mid-range.
    """
    flat = points.reshape(-1, 3)
    center = 0.5 * (flat[:, :2].min(axis=0) + flat[:, :2].max(axis=0))
    target = np.array([center[0], center[1], target_z])
    w, h = size
    step = max(1, flat.shape[0] // 20000)
    sample = flat[::step]
    for radius in np.arange(MIN_RADIUS, MAX_RADIUS + 1e-9, 0.1):
        ok = True
        for cam in ring_cameras(float(radius), size, target, center_xy=center, layout=layout):
            depth = cam.world_to_camera(sample)[:, 2]
            uv = cam.project(sample, distort=False)
            if (np.any(depth < 0.5) or np.any(uv[:, 0] < margin * w) or np.any(uv[:, 0] > (1 - margin) * w)
                    or np.any(uv[:, 1] < margin * h) or np.any(uv[:, 1] > (1 - margin) * h)):
                ok = False
                break
        if ok:
            return float(round(radius, 1)), target
    raise ValueError(f"the subject's motion spans {np.ptp(flat, axis=0).round(2)} m: no camera ring up to "
                     f"{MAX_RADIUS} m keeps it in view")
