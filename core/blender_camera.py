"""Conversion between the OpenCV camera model and Blender camera parameters (no bpy).

Blender's camera looks along its local -Z with +Y up; OpenCV's looks along +z with y down, so the
camera object's world rotation is ``R^T @ diag(1, -1, -1)``.

Blender's render frame runs edge to edge: normalised x = 0 at the left edge of the first pixel,
while OpenCV puts the centre of the first pixel at u = 0. Hence ``u_opencv = x_blender * w - 0.5``.

Derivation (Blender's ``BKE_camera_params_compute_viewplane``): with the fit dimension's pixel
count V (w for a horizontal fit, ``ycor * h`` for a vertical one, ``ycor = aspect_y / aspect_x``),
``fx = lens * V / sensor``, ``fy = fx / ycor``, ``cx + 0.5 = w / 2 - shift_x * V`` and
``cy + 0.5 = h / 2 + shift_y * V / ycor``. Blender renders no lens distortion and no skew; the full
OpenCV model is kept beside the camera (see ``adapters/scene_cameras.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .camera import Camera, CameraModelError

CV_TO_BLENDER_AXES = np.diag([1.0, -1.0, -1.0])
DEFAULT_SENSOR_MM = 36.0


@dataclass
class BlenderCameraParams:
    """What a Blender camera object and its scene need to reproduce an OpenCV camera.

    Attributes:
        lens: focal length, mm.
        sensor_width, sensor_height: mm; the one named by ``sensor_fit`` is the one used.
        sensor_fit: "HORIZONTAL" or "VERTICAL".
        shift_x, shift_y: lens shift in units of the fit dimension.
        pixel_aspect_x, pixel_aspect_y: scene render pixel aspect (both >= 1, one of them 1).
        resolution: (width, height) pixels, the scene's render resolution for this camera.
        matrix_world: (4, 4) camera object world matrix (metres, no scale).
    """

    lens: float
    sensor_width: float
    sensor_height: float
    sensor_fit: str
    shift_x: float
    shift_y: float
    pixel_aspect_x: float
    pixel_aspect_y: float
    resolution: tuple[int, int]
    matrix_world: np.ndarray


def blender_params(cam: Camera, sensor_mm: float = DEFAULT_SENSOR_MM) -> BlenderCameraParams:
    """Blender camera parameters of ``cam`` (distortion is not representable and is dropped here)."""
    K = cam.K
    if abs(K[0, 1]) > 1e-9 * K[0, 0]:
        raise CameraModelError(f"camera '{cam.name}': K has skew {K[0, 1]:g}, which Blender cannot express")
    w, h = cam.size
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
    # ycor = aspect_y / aspect_x = fx / fy; Blender wants both aspects >= 1.
    if fx >= fy:
        asp_x, asp_y = 1.0, fx / fy
    else:
        asp_x, asp_y = fy / fx, 1.0
    ycor = asp_y / asp_x
    horizontal = asp_x * w >= asp_y * h
    V = float(w) if horizontal else ycor * h
    lens = fx * sensor_mm / V
    shift_x = (w / 2.0 - cx - 0.5) / V
    shift_y = (cy + 0.5 - h / 2.0) * ycor / V
    other = sensor_mm * (h * ycor / w if horizontal else w / (h * ycor))
    sensor_w, sensor_h = (sensor_mm, other) if horizontal else (other, sensor_mm)
    M = np.eye(4)
    M[:3, :3] = cam.R.T @ CV_TO_BLENDER_AXES
    M[:3, 3] = cam.center
    return BlenderCameraParams(
        lens=lens, sensor_width=sensor_w, sensor_height=sensor_h,
        sensor_fit="HORIZONTAL" if horizontal else "VERTICAL",
        shift_x=shift_x, shift_y=shift_y, pixel_aspect_x=asp_x, pixel_aspect_y=asp_y,
        resolution=(int(w), int(h)), matrix_world=M,
    )


def camera_from_blender_params(p: BlenderCameraParams, name: str) -> Camera:
    """Inverse of :func:`blender_params` (distortion-free). ``sensor_fit`` "AUTO" is resolved as Blender does."""
    w, h = p.resolution
    ycor = p.pixel_aspect_y / p.pixel_aspect_x
    fit = p.sensor_fit
    if fit == "AUTO":
        fit = "HORIZONTAL" if p.pixel_aspect_x * w >= p.pixel_aspect_y * h else "VERTICAL"
        sensor = p.sensor_width
    else:
        sensor = p.sensor_width if fit == "HORIZONTAL" else p.sensor_height
    V = float(w) if fit == "HORIZONTAL" else ycor * h
    fx = p.lens * V / sensor
    fy = fx / ycor
    cx = w / 2.0 - p.shift_x * V - 0.5
    cy = h / 2.0 + p.shift_y * V / ycor - 0.5
    M = np.asarray(p.matrix_world, float)
    rot = M[:3, :3]
    scale = np.linalg.norm(rot, axis=0)
    rot = rot / scale
    R = (rot @ CV_TO_BLENDER_AXES).T
    t = -R @ M[:3, 3]
    K = np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1.0]])
    return Camera(name=name, K=K, dist=np.zeros(0), R=R, t=t, size=(w, h))


def blender_normalized_to_pixels(xy: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """(N, 2) Blender normalised frame coordinates (0..1, y up, edges) -> (N, 2) OpenCV pixels."""
    xy = np.asarray(xy, float).reshape(-1, 2)
    w, h = size
    return np.stack([xy[:, 0] * w - 0.5, (1.0 - xy[:, 1]) * h - 0.5], axis=1)
