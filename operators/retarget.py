"""``drapecap.retarget``: bake the tracked (keyed) armature's leg motion onto another armature.

Roles (pelvis, thighs, shins, feet) are found on both rigs by name (Blender, Rigify DEF-, Mixamo, MakeHuman,
Unreal, CMU) or given by JSON bone maps; the motion is transferred through world-space rotations with the
two rest poses matched (:mod:`..core.rig.retarget`), and keyed on the target in each bone's own rotation
mode, the pelvis location too (scaled by the leg-length ratio). Frames: the source's tracked frames
(its ``drapecap_confidence`` keys), else the frames keyed on its role bones; a given start / end range
keys every frame of the range instead. Keys on those frames are replaced; keys on other frames stay.
Everything is validated before the first key is written.
"""

from __future__ import annotations

import bpy
import numpy as np

from ..core.rig.bone_map import load_bone_map
from ..core.rig.errors import RigError
from ..core.rig.retarget import RetargetPlan, plan_retarget, retarget_pose, retargeted_rest_pose
from ..core.rig.roles import find_roles
from ..core.tracker.metrics import chain_angles_deg
from .generator_runner import GeneratorOperatorMixin, UserError
from .results import action_fcurves, tracked_frames
from .rig_data import check_writable, read_armature, read_pose_matrices, write_pose_keyframes

_OFFSET_COLUMNS = ("hip_flexion", "hip_abduction", "hip_internal_rotation", "knee_flexion")
_OFFSET_REPORT_DEG = 0.5


def _armature(name: str, what: str) -> bpy.types.Object:
    if not name:
        raise UserError(f"no {what} armature given")
    obj = bpy.data.objects.get(name)
    if obj is None:
        raise UserError(f"{what} armature: no object named '{name}'")
    if obj.type != "ARMATURE":
        raise UserError(f"{what} '{obj.name}' is not an armature (it is a {obj.type.lower()} object)")
    if obj.mode == "EDIT":
        raise UserError(f"{what} armature '{obj.name}' is in Edit Mode; leave it first")
    return obj


def _roles(obj: bpy.types.Object, bone_map_path: str):
    bone_map = load_bone_map(bpy.path.abspath(bone_map_path)) if bone_map_path else None
    arm = read_armature(obj)
    return arm, find_roles(arm, bone_map)


def keyed_frames(obj: bpy.types.Object, bones: list[str]) -> list[int]:
    """Frames with a key on any pose-bone channel of ``bones`` (sorted, whole frames)."""
    prefixes = tuple(obj.pose.bones[b].path_from_id() + "." for b in bones)
    return sorted({int(round(k.co[0])) for fc in action_fcurves(obj) if fc.data_path.startswith(prefixes)
                   for k in fc.keyframe_points})


def rest_offsets_deg(plan: RetargetPlan) -> dict[str, float]:
    """Angle column -> constant offset (deg) the target reads in its own rest frame when the source is at rest."""
    target = chain_angles_deg(plan.target, retargeted_rest_pose(plan))
    source = chain_angles_deg(plan.source, plan.source.chain.rest_pose())
    return {c: float(target[c][0] - source[c][0]) for c in target if c.rsplit("_", 1)[0] in _OFFSET_COLUMNS}


class DRAPECAP_OT_retarget(GeneratorOperatorMixin, bpy.types.Operator):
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

    def _frames(self, src: bpy.types.Object, bones: list[str]) -> list[int]:
        if self.frame_start or self.frame_end:
            start = self.frame_start or bpy.context.scene.frame_start
            end = self.frame_end or bpy.context.scene.frame_end
            if end < start:
                raise UserError(f"frame range {start}..{end} is empty")
            return list(range(start, end + 1))
        frames = tracked_frames(src) or keyed_frames(src, bones)
        if not frames:
            raise UserError(f"source armature '{src.name}' has no tracked or keyed frames on its leg bones; "
                            f"track it first or give a frame range")
        return frames

    def start(self, context):
        src = _armature(self.source, "source")
        tgt = _armature(self.target, "target")
        if src == tgt:
            raise UserError(f"source and target are the same armature '{src.name}'")
        try:
            src_arm, src_roles = _roles(src, self.source_bone_map)
            tgt_arm, tgt_roles = _roles(tgt, self.bone_map)
            plan = plan_retarget(src_arm, src_roles, tgt_arm, tgt_roles, match_rest=self.match_rest)
            check_writable(tgt, plan.bones)
        except RigError as exc:
            raise UserError(str(exc)) from None
        frames = self._frames(src, list(src_roles.values()))
        self._src, self._tgt, self._plan, self._frames_done = src, tgt, plan, []
        self._saved_frame = context.scene.frame_current
        return self._poses(context.scene, frames), len(frames)

    def _poses(self, scene: bpy.types.Scene, frames: list[int]):
        """Yield (frame, target bone -> matrix_basis) per frame (the scene is set to each frame to evaluate it)."""
        plan, src, tgt = self._plan, self._src, self._tgt
        roles = plan.source.roles
        root_parent = plan.target.armature.bone(plan.target.roles["pelvis"]).parent
        for f in frames:
            scene.frame_set(f)
            A = np.array(src.evaluated_get(bpy.context.evaluated_depsgraph_get()).matrix_world, dtype=np.float64)
            posed = read_pose_matrices(src, list(roles.values()))
            world = {r: A @ posed[b] for r, b in roles.items()}
            parent = read_pose_matrices(tgt, [root_parent])[root_parent] if root_parent else None
            yield f, retarget_pose(plan, world, root_parent_posed=parent).basis

    def consume(self, context, item) -> None:
        frame, basis = item
        write_pose_keyframes(self._tgt, basis, frame)
        self._frames_done.append(frame)

    def finish(self, context, cancelled: bool) -> None:
        context.scene.frame_set(self._saved_frame)
        if not self._frames_done:
            return
        offsets = {c: v for c, v in rest_offsets_deg(self._plan).items() if abs(v) >= _OFFSET_REPORT_DEG}
        note = ("; the target's rest pose differs, so its own angles read constant offsets: "
                + ", ".join(f"{c} {v:+.1f} deg" for c, v in offsets.items())) if offsets and self.match_rest else ""
        done = self._frames_done
        self.report({"INFO"}, f"retargeted '{self._src.name}' onto '{self._tgt.name}': {len(done)} frames "
                              f"{done[0]}..{done[-1]}, {len(self._plan.bones)} bones, pelvis moves scaled by "
                              f"{self._plan.leg_scale:.3f} (leg lengths){note}")


class DRAPECAP_PG_retarget(bpy.types.PropertyGroup):
    """Results panel inputs for retargeting (``scene.drapecap_retarget``)."""

    target: bpy.props.PointerProperty(name="Target", type=bpy.types.Object,
                                      poll=lambda self, obj: obj.type == "ARMATURE",
                                      description="Armature to bake the tracked motion onto")
    bone_map: bpy.props.StringProperty(name="Target Bone Map", subtype="FILE_PATH",
                                       description="JSON {role: bone} for a target whose bone names are not recognised")


def register_extra() -> None:
    bpy.types.Scene.drapecap_retarget = bpy.props.PointerProperty(type=DRAPECAP_PG_retarget)


def unregister_extra() -> None:
    del bpy.types.Scene.drapecap_retarget


CLASSES = (DRAPECAP_PG_retarget, DRAPECAP_OT_retarget)
