"""``drapecap.track``: track the armature through the silhouettes and bake it as keyframes."""

from __future__ import annotations

import bpy

from ..adapters.operator_runner import JobOperatorMixin
from ..adapters.tracking import track_armature


class DRAPECAP_OT_track(JobOperatorMixin, bpy.types.Operator):
    """Track the armature through the cameras' footage and key its pose in every frame (ESC cancels; tracked frames stay keyed)"""

    bl_idname = "drapecap.track"
    bl_label = "Track"
    bl_options = {"REGISTER", "UNDO"}

    armature: bpy.props.StringProperty(name="Armature", description="Armature object to track and key")
    body: bpy.props.StringProperty(name="Body", description="Mesh skinned to the armature")
    skirt: bpy.props.StringProperty(
        name="Skirt", description="Tube-shaped skirt mesh draped on the legs in the fit (empty: no cloth model)")
    cache_path: bpy.props.StringProperty(
        name="Skirt Cache", subtype="FILE_PATH",
        description="The .pc2 point cache the draped skirt is written to (empty: beside the .blend)")
    frame_start: bpy.props.IntProperty(name="Start", default=0, description="First frame (0: the scene's start)")
    frame_end: bpy.props.IntProperty(name="End", default=0, description="Last frame (0: the scene's end)")
    bone_map: bpy.props.StringProperty(name="Bone Map", subtype="FILE_PATH",
                                       description="JSON {role: bone} for rigs whose bone names are not recognised")
    use_armature_pose: bpy.props.BoolProperty(
        name="Start From Armature Pose", default=False,
        description="Use the armature's pose at the first frame as the starting guess instead of finding it")
    use_segmentation: bpy.props.BoolProperty(
        name="Level-Set Segmentation", default=True,
        description="Segment each view with the model's shape prior (off: background-plate difference only)")
    icp_iterations: bpy.props.IntProperty(name="ICP Rounds", default=10, min=1, max=50)
    ring_coupling: bpy.props.IntProperty(
        name="Ring Coupling", default=0, min=0, max=50,
        description="Pull the skirt's rings together every this many draping iterations (0: off, the paper's "
                    "draping). Drapes a raised thigh like cloth does (hip flexion error on a knee-up take 1.5 deg "
                    "instead of 4) at 2-3 times the draping time")

    def start(self, context):
        self._interactive = not bpy.app.background
        return track_armature(context.scene, self.armature, self.body, skirt=self.skirt, cache_path=self.cache_path,
                              frame_start=self.frame_start, frame_end=self.frame_end, bone_map=self.bone_map,
                              use_armature_pose=self.use_armature_pose, use_segmentation=self.use_segmentation,
                              icp_iterations=self.icp_iterations, ring_coupling=self.ring_coupling)

    def on_result(self, context, result) -> None:
        if self._interactive:
            context.scene.frame_set(result.frame)


CLASSES = (DRAPECAP_OT_track,)
