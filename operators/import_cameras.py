"""``drapecap.import_cameras``: a calibration file -> one camera object per calibrated camera; ``drapecap.look_through``."""

from __future__ import annotations

import bpy
from bpy_extras.io_utils import ImportHelper

from ..adapters.camera_import import import_cameras
from ..adapters.operator_runner import ReportingOperatorMixin
from ..adapters.scene_cameras import look_through
from ..addon.preferences import UP_AXES

UNITS_ITEMS = [
    ("auto", "Auto", "Detect metres or millimetres from the rig's scale"),
    ("m", "Metres", ""),
    ("cm", "Centimetres", ""),
    ("mm", "Millimetres", ""),
]
DEFAULT_UP = "DEFAULT"
UP_ITEMS = [(DEFAULT_UP, "Default", "The Default Up Axis of the extension's preferences (+Z unless changed)")] + [
    (a, a, f"The calibration's {a} axis points up") for a in UP_AXES]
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


class DRAPECAP_OT_import_cameras(ReportingOperatorMixin, bpy.types.Operator, ImportHelper):
    """Import calibrated cameras (Pose2Sim, anipose, FreeMoCap, Caliscope, EasyMocap, Qualisys, OpenCV)"""

    bl_idname = "drapecap.import_cameras"
    bl_label = "Import Cameras"
    bl_options = {"REGISTER", "UNDO"}

    filter_glob: bpy.props.StringProperty(default="*.toml;*.yml;*.yaml;*.json;*.txt;*.xml", options={"HIDDEN"})
    calibration_format: bpy.props.EnumProperty(name="Format", items=FORMAT_ITEMS, default="auto")
    units: bpy.props.EnumProperty(name="Units", items=UNITS_ITEMS, default="auto")
    up_axis: bpy.props.EnumProperty(name="Up Axis", items=UP_ITEMS, default=DEFAULT_UP)

    def run(self, context, report) -> None:
        import_cameras(context.scene, self.filepath, self.calibration_format, self.units,
                       None if self.up_axis == DEFAULT_UP else self.up_axis, report=report)


class DRAPECAP_OT_look_through(ReportingOperatorMixin, bpy.types.Operator):
    """Make this camera the scene camera and set the render size to its own image size"""

    bl_idname = "drapecap.look_through"
    bl_label = "Look Through"
    bl_options = {"REGISTER", "UNDO"}

    camera: bpy.props.StringProperty(name="Camera")

    def run(self, context, report) -> None:
        look_through(context.scene, self.camera)


CLASSES = (DRAPECAP_OT_import_cameras, DRAPECAP_OT_look_through)
