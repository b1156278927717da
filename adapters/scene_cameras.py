"""bpy side of the camera model: core ``Camera`` <-> Blender camera objects.

The full OpenCV model (K, distortion, image size, fisheye flag) is kept on the object as custom
properties, because Blender's render camera has no lens distortion and one resolution per scene.
"""

from __future__ import annotations

import bpy
import numpy as np
from mathutils import Matrix

from ..core.blender_camera import blender_params
from ..core.camera import Camera
from . import custom_properties as props
from .jobs import UserError

# matrix_world is single precision: a stored double-precision pose within this of it is used as is.
POSE_MATCH_TOLERANCE = 1e-5


def create_camera_object(cam: Camera, collection: bpy.types.Collection, scene: bpy.types.Scene | None = None,
                         source: str = "") -> bpy.types.Object:
    """A new camera object named after ``cam`` in ``collection``, with the OpenCV model stored on it."""
    data = bpy.data.cameras.new(cam.name)
    obj = bpy.data.objects.new(cam.name, data)
    collection.objects.link(obj)
    write_camera(obj, cam, source=source)
    if scene is not None and scene.camera is None:
        scene.camera = obj
        apply_camera_resolution(scene, obj)
    return obj


def write_camera(obj: bpy.types.Object, cam: Camera, source: str = "") -> None:
    """Set ``obj`` (a camera object) to reproduce ``cam`` and store the full model on it."""
    p = blender_params(cam)
    data = obj.data
    data.type = "PERSP"
    data.lens_unit = "MILLIMETERS"
    data.sensor_fit = p.sensor_fit
    data.sensor_width = p.sensor_width
    data.sensor_height = p.sensor_height
    data.lens = p.lens
    data.shift_x = p.shift_x
    data.shift_y = p.shift_y
    data.clip_start = 0.01
    data.clip_end = 1000.0
    obj.rotation_mode = "QUATERNION"
    obj.matrix_world = Matrix(p.matrix_world.tolist())
    obj[props.CAMERA_NAME] = cam.name
    obj[props.CAMERA_K] = [float(v) for v in cam.K.reshape(-1)]
    obj[props.CAMERA_DIST] = [float(v) for v in cam.dist.reshape(-1)]
    obj[props.CAMERA_SIZE] = [int(cam.size[0]), int(cam.size[1])]
    obj[props.CAMERA_FISHEYE] = bool(cam.fisheye)
    obj[props.CAMERA_R] = [float(v) for v in cam.R.reshape(-1)]
    obj[props.CAMERA_T] = [float(v) for v in cam.t.reshape(-1)]
    if source:
        obj[props.CAMERA_SOURCE] = source
    # Aspect is per scene in Blender; keep this camera's so it can be applied when it renders.
    obj[props.CAMERA_PIXEL_ASPECT] = [float(p.pixel_aspect_x), float(p.pixel_aspect_y)]


def is_drapecap_camera(obj: bpy.types.Object) -> bool:
    return obj is not None and obj.type == "CAMERA" and props.CAMERA_K in obj


def scene_cameras(scene: bpy.types.Scene) -> list[bpy.types.Object]:
    """DrapeCap camera objects in the scene, by name."""
    return sorted((o for o in scene.objects if is_drapecap_camera(o)), key=lambda o: o.name)


def camera_from_object(obj: bpy.types.Object, update: bool = True) -> Camera:
    """The OpenCV ``Camera`` of a DrapeCap camera object (pose read from its current world matrix).

    ``matrix_world`` is stale after a script moves the object until the depsgraph is evaluated, so
    by default the view layer is updated first.
    """
    if not is_drapecap_camera(obj):
        raise ValueError(f"object '{obj.name if obj else None}' is not a DrapeCap camera")
    if update and bpy.context.view_layer is not None:
        bpy.context.view_layer.update()
    M = np.array(obj.matrix_world, dtype=np.float64)
    rot = M[:3, :3] / np.linalg.norm(M[:3, :3], axis=0)
    R = (rot @ np.diag([1.0, -1.0, -1.0])).T
    t = -R @ M[:3, 3]
    if props.CAMERA_R in obj and props.CAMERA_T in obj:
        R0 = np.array(list(obj[props.CAMERA_R]), dtype=np.float64).reshape(3, 3)
        t0 = np.array(list(obj[props.CAMERA_T]), dtype=np.float64)
        scale = max(1.0, float(np.linalg.norm(M[:3, 3])))
        if np.abs(R0 - R).max() < POSE_MATCH_TOLERANCE and np.abs(t0 - t).max() < POSE_MATCH_TOLERANCE * scale:
            R, t = R0, t0  # the object was not moved since import: keep the exact calibration
    dist = np.array(list(obj[props.CAMERA_DIST]), dtype=np.float64)
    return Camera(name=str(obj.get(props.CAMERA_NAME, obj.name)), K=np.array(list(obj[props.CAMERA_K])), dist=dist,
                  R=R, t=t, size=tuple(int(v) for v in obj[props.CAMERA_SIZE]), fisheye=bool(obj[props.CAMERA_FISHEYE]))


def apply_camera_resolution(scene: bpy.types.Scene, obj: bpy.types.Object) -> None:
    """Set the scene's render size and pixel aspect to this camera's own (Blender has one per scene)."""
    if not is_drapecap_camera(obj):
        return
    w, h = (int(v) for v in obj[props.CAMERA_SIZE])
    ax, ay = (float(v) for v in obj.get(props.CAMERA_PIXEL_ASPECT, (1.0, 1.0)))
    r = scene.render
    if (r.resolution_x, r.resolution_y, r.resolution_percentage) != (w, h, 100):
        r.resolution_x, r.resolution_y, r.resolution_percentage = w, h, 100
    if abs(r.pixel_aspect_x - ax) > 1e-9 or abs(r.pixel_aspect_y - ay) > 1e-9:
        r.pixel_aspect_x, r.pixel_aspect_y = ax, ay


def look_through(scene: bpy.types.Scene, camera: str) -> None:
    """Make the DrapeCap camera object named ``camera`` the scene camera, with its own render size and pixel aspect."""
    obj = bpy.data.objects.get(camera)
    if not is_drapecap_camera(obj):
        raise UserError(f"'{camera}' is not a DrapeCap camera")
    scene.camera = obj
    apply_camera_resolution(scene, obj)


@bpy.app.handlers.persistent
def _sync_resolution_to_active_camera(scene: bpy.types.Scene, *_args) -> None:
    apply_camera_resolution(scene, scene.camera)


HANDLER_LISTS = ("frame_change_pre", "render_init")


def register_extra() -> None:
    for name in HANDLER_LISTS:
        handlers = getattr(bpy.app.handlers, name)
        if _sync_resolution_to_active_camera not in handlers:
            handlers.append(_sync_resolution_to_active_camera)


def unregister_extra() -> None:
    for name in HANDLER_LISTS:
        handlers = getattr(bpy.app.handlers, name)
        while _sync_resolution_to_active_camera in handlers:
            handlers.remove(_sync_resolution_to_active_camera)
