"""``drapecap.import_cameras``: a calibration file -> one camera object per calibrated camera."""

from __future__ import annotations

import os

import bpy
from bpy_extras.io_utils import ImportHelper

from ..core.calibration import CalibrationError, Rig, load_calibration
from .scene_cameras import PROP_SOURCE, apply_camera_resolution, create_camera_object, is_drapecap_camera

CAMERA_COLLECTION = "DrapeCap Cameras"

UNITS_ITEMS = [
    ("auto", "Auto", "Detect metres or millimetres from the rig's scale"),
    ("m", "Metres", ""),
    ("cm", "Centimetres", ""),
    ("mm", "Millimetres", ""),
]
UP_ITEMS = [(a, a, f"The calibration's {a} axis points up") for a in ("+Z", "-Z", "+Y", "-Y", "+X", "-X")]
FORMAT_ITEMS = [
    ("auto", "Auto-detect", "Detect the format from the file's content"),
    ("pose2sim", "Pose2Sim TOML", ""),
    ("anipose", "anipose TOML", ""),
    ("freemocap", "FreeMoCap TOML", ""),
    ("caliscope", "Caliscope camera_array.toml", ""),
    ("easymocap", "EasyMocap intri/extri.yml", ""),
    ("qualisys", "Qualisys .qca.txt", ""),
    ("opencv", "OpenCV FileStorage (one camera)", ""),
]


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
    doomed = [o for o in bpy.data.objects if is_drapecap_camera(o) and o.get(PROP_SOURCE) == source]
    for obj in doomed:
        data = obj.data
        bpy.data.objects.remove(obj, do_unlink=True)
        if data is not None and data.users == 0:
            bpy.data.cameras.remove(data)
    return len(doomed)


def add_rig_to_scene(rig: Rig, scene: bpy.types.Scene) -> list[bpy.types.Object]:
    """Create the rig's cameras in the scene, replacing an earlier import of the same file."""
    source = os.path.abspath(str(rig.source))
    had_active = scene.camera is not None and scene.camera.get(PROP_SOURCE) == source
    remove_cameras_from(source)
    col = camera_collection(scene)
    objects = [create_camera_object(cam, col, scene, source=source) for cam in rig.cameras]
    if objects and (scene.camera is None or had_active):
        scene.camera = objects[0]
    if scene.camera is not None:
        apply_camera_resolution(scene, scene.camera)
    scene.drapecap.calibration_path = source
    return objects


class DRAPECAP_OT_import_cameras(bpy.types.Operator, ImportHelper):
    """Import calibrated cameras (Pose2Sim, anipose, FreeMoCap, Caliscope, EasyMocap, Qualisys, OpenCV)"""

    bl_idname = "drapecap.import_cameras"
    bl_label = "Import Cameras"
    bl_options = {"REGISTER", "UNDO"}

    filter_glob: bpy.props.StringProperty(default="*.toml;*.yml;*.yaml;*.json;*.txt;*.xml", options={"HIDDEN"})
    calibration_format: bpy.props.EnumProperty(name="Format", items=FORMAT_ITEMS, default="auto")
    units: bpy.props.EnumProperty(name="Units", items=UNITS_ITEMS, default="auto")
    up_axis: bpy.props.EnumProperty(name="Up Axis", items=UP_ITEMS, default="+Z")

    def execute(self, context):
        try:
            rig = load_calibration(self.filepath, fmt=self.calibration_format, units=self.units, up=self.up_axis)
        except (CalibrationError, OSError) as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        objects = add_rig_to_scene(rig, context.scene)
        for warning in rig.warnings:
            self.report({"WARNING"}, warning)
        self.report({"INFO"}, f"Imported {len(objects)} cameras from {os.path.basename(self.filepath)} "
                              f"({rig.format}; units {rig.units}: {rig.units_reason}; up {rig.up})")
        return {"FINISHED"}


class DRAPECAP_OT_look_through(bpy.types.Operator):
    """Make this camera the scene camera and set the render size to its own image size"""

    bl_idname = "drapecap.look_through"
    bl_label = "Look Through"
    bl_options = {"REGISTER", "UNDO"}

    camera: bpy.props.StringProperty(name="Camera")

    def execute(self, context):
        obj = bpy.data.objects.get(self.camera)
        if not is_drapecap_camera(obj):
            self.report({"ERROR"}, f"'{self.camera}' is not a DrapeCap camera")
            return {"CANCELLED"}
        context.scene.camera = obj
        apply_camera_resolution(context.scene, obj)
        return {"FINISHED"}


CLASSES = (DRAPECAP_OT_import_cameras, DRAPECAP_OT_look_through)
