"""``drapecap.render_overlays``: the posed body and skirt drawn over every camera's footage (adapters/overlay.py)."""

from __future__ import annotations

import bpy

from ..adapters.operator_runner import JobOperatorMixin
from ..adapters.overlay import render_overlays

METHODS = (("FAST", "Fast (OpenCV)", "Project and fill the meshes with OpenCV (fast preview)"),
           ("RENDER", "Render (Workbench)", "Workbench render, distorted with the lens model and composited"))


class DRAPECAP_OT_render_overlays(JobOperatorMixin, bpy.types.Operator):
    """Draw the posed body and skirt over every camera's footage as PNG frames and a video per camera (ESC cancels; frames written stay)"""

    bl_idname = "drapecap.render_overlays"
    bl_label = "Render Overlays"
    bl_options = {"REGISTER"}

    directory: bpy.props.StringProperty(name="Folder", subtype="DIR_PATH", default="//overlays",
                                        description="Output folder (<camera>/<frame>.png and <camera>.mp4)")
    objects: bpy.props.StringProperty(
        name="Objects", description="Mesh objects to draw, comma-separated (empty: the Track panel's body and skirt "
                                    "and the meshes its armature deforms)")
    method: bpy.props.EnumProperty(name="Method", items=METHODS, default="FAST")
    frame_start: bpy.props.IntProperty(name="Start", default=0, description="First frame (0: the scene's start)")
    frame_end: bpy.props.IntProperty(name="End", default=0, description="Last frame (0: the scene's end)")
    alpha: bpy.props.FloatProperty(name="Opacity", default=0.6, min=0.0, max=1.0)
    outline: bpy.props.BoolProperty(name="Outline", default=True, description="Draw the model's outline")
    write_video: bpy.props.BoolProperty(name="Video", default=True, description="Also write <camera>.mp4")
    write_masks: bpy.props.BoolProperty(name="Masks", default=False,
                                        description="Also write the model masks to masks/<camera>/<frame>.png")

    def start(self, context):
        return render_overlays(context, self.directory, self.objects, self.method, self.frame_start, self.frame_end,
                               self.alpha, self.outline, self.write_video, self.write_masks)


CLASSES = (DRAPECAP_OT_render_overlays,)
