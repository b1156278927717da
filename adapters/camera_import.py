"""A calibration file -> one camera object per calibrated camera, in the "DrapeCap Cameras" collection."""

from __future__ import annotations

import os

import bpy

from ..addon.preferences import default_up_axis
from ..core.calibration import CalibrationError, Rig, load_calibration
from . import custom_properties as props
from .jobs import Report, silent, user_errors
from .scene_cameras import apply_camera_resolution, create_camera_object, is_drapecap_camera

CAMERA_COLLECTION = "DrapeCap Cameras"


def camera_collection(scene: bpy.types.Scene) -> bpy.types.Collection:
    """The scene's "DrapeCap Cameras" collection, created and linked when missing."""
    col = bpy.data.collections.get(CAMERA_COLLECTION)
    if col is None:
        col = bpy.data.collections.new(CAMERA_COLLECTION)
    if col.name not in scene.collection.children and not _is_linked_below(scene.collection, col):
        scene.collection.children.link(col)
    return col


def _is_linked_below(root: bpy.types.Collection, col: bpy.types.Collection) -> bool:
    return any(child == col or _is_linked_below(child, col) for child in root.children)


def remove_cameras_from(source: str) -> int:
    """Delete the camera objects (and their data) an earlier import of ``source`` made."""
    doomed = [o for o in bpy.data.objects if is_drapecap_camera(o) and o.get(props.CAMERA_SOURCE) == source]
    for obj in doomed:
        data = obj.data
        bpy.data.objects.remove(obj, do_unlink=True)
        if data is not None and data.users == 0:
            bpy.data.cameras.remove(data)
    return len(doomed)


def add_rig_to_scene(rig: Rig, scene: bpy.types.Scene) -> list[bpy.types.Object]:
    """Create the rig's cameras in the scene, replacing an earlier import of the same file."""
    source = os.path.abspath(str(rig.source))
    had_active = scene.camera is not None and scene.camera.get(props.CAMERA_SOURCE) == source
    remove_cameras_from(source)
    col = camera_collection(scene)
    objects = [create_camera_object(cam, col, scene, source=source) for cam in rig.cameras]
    if objects and (scene.camera is None or had_active):
        scene.camera = objects[0]
    if scene.camera is not None:
        apply_camera_resolution(scene, scene.camera)
    scene.drapecap.calibration_path = source
    return objects


def import_cameras(scene: bpy.types.Scene, filepath: str, calibration_format: str = "auto", units: str = "auto",
                   up_axis: str | None = None, report: Report = silent) -> list[bpy.types.Object]:
    """Import a calibration file's cameras into ``scene`` (replacing an earlier import of it); returns them.

    Args:
        calibration_format: "auto" (detected from the content) or a format name (core.calibration).
        units: "auto" (detected from the rig's scale), "m", "cm" or "mm".
        up_axis: the file's axis that points up, "+Z" ... "-X" (None: the *Default Up Axis* preference).

    Raises:
        UserError (the scene unchanged) when the file cannot be read or parsed.
    """
    up = up_axis or default_up_axis()
    with user_errors(CalibrationError, OSError):
        rig = load_calibration(filepath, fmt=calibration_format, units=units, up=up)
    objects = add_rig_to_scene(rig, scene)
    for warning in rig.warnings:
        report("WARNING", warning)
    report("INFO", f"Imported {len(objects)} cameras from {os.path.basename(filepath)} "
                   f"({rig.format}; units {rig.units}: {rig.units_reason}; up {rig.up})")
    return objects
