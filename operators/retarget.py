"""``drapecap.retarget``: bake the tracked (keyed) armature's leg motion onto another armature."""

from __future__ import annotations

import bpy

from ..adapters.operator_runner import JobOperatorMixin
from ..adapters.retarget import retarget


class DRAPECAP_OT_retarget(JobOperatorMixin, bpy.types.Operator):
    """Bake the source armature's leg motion onto the target armature: same world directions of thighs, shins and feet whatever the rest poses and bone rolls (ESC cancels; baked frames stay)"""

    bl_idname = "drapecap.retarget"
    bl_label = "Retarget"
    bl_options = {"REGISTER", "UNDO"}

    source: bpy.props.StringProperty(name="Source", description="Tracked (keyed) armature whose motion to transfer")
    target: bpy.props.StringProperty(name="Target", description="Armature to key (Rigify, Mixamo, MakeHuman, ...)")
    bone_map: bpy.props.StringProperty(name="Target Bone Map", subtype="FILE_PATH",
                                       description="JSON {role: bone} for a target whose bone names are not recognised")
    source_bone_map: bpy.props.StringProperty(name="Source Bone Map", subtype="FILE_PATH",
                                              description="JSON {role: bone} for the source, if needed")
    frame_start: bpy.props.IntProperty(name="Start", default=0,
                                       description="First frame (0 with End 0: the source's tracked frames)")
    frame_end: bpy.props.IntProperty(name="End", default=0,
                                     description="Last frame (0 with Start 0: the source's tracked frames)")
    match_rest: bpy.props.BoolProperty(
        name="Match Rest Pose", default=True,
        description="Pose the target's legs along the source's (same look); off: add the source's rotations "
                    "from its rest to the target's rest pose (an A-pose target keeps its spread)")

    def start(self, context):
        return retarget(context.scene, self.source, self.target, self.bone_map, self.source_bone_map,
                        self.frame_start, self.frame_end, self.match_rest)


CLASSES = (DRAPECAP_OT_retarget,)
