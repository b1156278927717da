"""``drapecap.export_report``: the angle plot (PNG) and the short report (Markdown, JSON) of a tracked armature."""

from __future__ import annotations

import bpy

from ..adapters.operator_runner import ReportingOperatorMixin
from ..adapters.report import export_report


class DRAPECAP_OT_export_report(ReportingOperatorMixin, bpy.types.Operator):
    """Write the knee / hip angle plot (PNG) and a short accuracy report (Markdown and JSON) of the tracked armature into a folder"""

    bl_idname = "drapecap.export_report"
    bl_label = "Export Plot and Report"

    armature: bpy.props.StringProperty(name="Armature", description="Tracked armature (empty: active)")
    directory: bpy.props.StringProperty(name="Folder", subtype="DIR_PATH",
                                        description="Folder to write angles.png, report.md and report.json into "
                                                    "(created if only it is missing)")
    truth_csv: bpy.props.StringProperty(name="Truth Angles", subtype="FILE_PATH",
                                        description="Optional ground-truth angles CSV (a take's truth/angles.csv)")
    bone_map: bpy.props.StringProperty(name="Bone Map", subtype="FILE_PATH",
                                       description="JSON {role: bone} for rigs whose bone names are not recognised")
    take_name: bpy.props.StringProperty(name="Take", description="Name in the title (empty: the armature's name)")
    seconds_per_frame: bpy.props.FloatProperty(name="Time per Frame", default=0.0, min=0.0, unit="TIME_ABSOLUTE",
                                               description="Tracking time per frame in seconds (0: not measured)")
    filter_folder: bpy.props.BoolProperty(default=True, options={"HIDDEN"})

    def invoke(self, context, event):
        if not self.directory and context.window is not None and not bpy.app.background:
            context.window_manager.fileselect_add(self)
            return {"RUNNING_MODAL"}
        return self.execute(context)

    def run(self, context, report) -> None:
        export_report(context, self.armature, self.directory, self.truth_csv, self.bone_map, self.take_name,
                      self.seconds_per_frame, report=report)


CLASSES = (DRAPECAP_OT_export_report,)
