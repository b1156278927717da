"""Export operators: ``drapecap.export_bvh``, ``drapecap.export_fbx``, ``drapecap.export_angles_csv``.

Each wraps its function in adapters/exports.py; in the UI, an export without a file path opens the file
browser first.
"""

from __future__ import annotations

import bpy

from ..adapters.exports import export_angles_csv, export_bvh, export_fbx
from ..adapters.operator_runner import ReportingOperatorMixin


def _export_properties(ext: str, armature: str, first: str = "", last: str = "") -> type:
    """The property block of an export operator: the ``ext`` file filter, the armature (``armature`` describes
    it), the file to write and, when ``first`` / ``last`` say what 0 means, the frame range."""
    props = {
        "filter_glob": bpy.props.StringProperty(default=f"*{ext}", options={"HIDDEN"}),
        "armature": bpy.props.StringProperty(name="Armature", description=f"{armature} (empty: active)"),
        "filepath": bpy.props.StringProperty(name="File", subtype="FILE_PATH",
                                             description=f"{ext[1:].upper()} file to write"),
    }
    if first:
        props["frame_start"] = bpy.props.IntProperty(name="Start", default=0, description=f"First frame (0: {first})")
        props["frame_end"] = bpy.props.IntProperty(name="End", default=0, description=f"Last frame (0: {last})")
    return type(f"_{ext[1:].upper()}ExportProperties", (), {"__annotations__": props})


class _ExportOperator(ReportingOperatorMixin):
    """In the UI, an export without a file path opens the file browser first (named after the armature)."""

    def invoke(self, context, event):
        if not self.filepath and context.window is not None and not bpy.app.background:
            self.filepath = bpy.path.ensure_ext(bpy.path.clean_name(
                self.armature or getattr(context.active_object, "name", "drapecap")), self.filename_ext)
            context.window_manager.fileselect_add(self)
            return {"RUNNING_MODAL"}
        return self.execute(context)


class DRAPECAP_OT_export_bvh(_ExportOperator, _export_properties(".bvh", "Armature to export", "the scene's start",
                                                                 "the scene's end"), bpy.types.Operator):
    """Export the armature's motion as BVH with Blender's own exporter"""

    bl_idname = "drapecap.export_bvh"
    bl_label = "Export BVH"
    filename_ext = ".bvh"

    def run(self, context, report) -> None:
        export_bvh(context, self.armature, self.filepath, self.frame_start, self.frame_end, report=report)


class DRAPECAP_OT_export_fbx(_ExportOperator, _export_properties(".fbx", "Armature to export", "the first tracked frame",
                                                                 "the last tracked frame"), bpy.types.Operator):
    """Export the armature (and optionally its skinned meshes) with its animation on the tracked frames as FBX, with Blender's own exporter"""

    bl_idname = "drapecap.export_fbx"
    bl_label = "Export FBX"
    filename_ext = ".fbx"

    include_meshes: bpy.props.BoolProperty(name="Skinned Meshes", default=False,
                                           description="Also export the meshes deformed by the armature")

    def run(self, context, report) -> None:
        export_fbx(context, self.armature, self.filepath, self.include_meshes, self.frame_start, self.frame_end,
                   report=report)


class DRAPECAP_OT_export_angles_csv(_ExportOperator, _export_properties(".csv", "Tracked armature"),
                                    bpy.types.Operator):
    """Write the anatomical joint angles of every tracked frame as CSV (the take's angles.csv format)"""

    bl_idname = "drapecap.export_angles_csv"
    bl_label = "Export Angles CSV"
    filename_ext = ".csv"

    bone_map: bpy.props.StringProperty(name="Bone Map", subtype="FILE_PATH",
                                       description="JSON {role: bone} for rigs whose bone names are not recognised")

    def run(self, context, report) -> None:
        export_angles_csv(context, self.armature, self.filepath, self.bone_map, report=report)


CLASSES = (DRAPECAP_OT_export_bvh, DRAPECAP_OT_export_angles_csv, DRAPECAP_OT_export_fbx)
