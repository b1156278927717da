"""Baking a tracked (keyed) armature's leg motion onto another armature.

Roles (pelvis, thighs, shins, feet) are found on both rigs by name (Blender, Rigify DEF-, Mixamo, MakeHuman,
Unreal, CMU) or given by JSON bone maps; the motion is transferred through world-space rotations with the
two rest poses matched (:mod:`..core.rig.retarget`), and keyed on the target in each bone's own rotation
mode, the pelvis location too (scaled by the leg-length ratio). Frames: the source's tracked frames
(its ``custom_properties.CONFIDENCE`` keys), else the frames keyed on its role bones; a given start / end
range keys every frame of the range instead. Keys on those frames are replaced; keys on other frames stay.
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
from .animation import keyed_frames, tracked_frames
from .jobs import Job, UserError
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


def rest_offsets_deg(plan: RetargetPlan) -> dict[str, float]:
    """Angle column -> constant offset (deg) the target reads in its own rest frame when the source is at rest."""
    target = chain_angles_deg(plan.target, retargeted_rest_pose(plan))
    source = chain_angles_deg(plan.source, plan.source.chain.rest_pose())
    return {c: float(target[c][0] - source[c][0]) for c in target if c.rsplit("_", 1)[0] in _OFFSET_COLUMNS}


def _frames(scene: bpy.types.Scene, src: bpy.types.Object, bones: list[str], frame_start: int,
            frame_end: int) -> list[int]:
    if frame_start or frame_end:
        start = frame_start or scene.frame_start
        end = frame_end or scene.frame_end
        if end < start:
            raise UserError(f"frame range {start}..{end} is empty")
        return list(range(start, end + 1))
    frames = tracked_frames(src) or keyed_frames(src, bones)
    if not frames:
        raise UserError(f"source armature '{src.name}' has no tracked or keyed frames on its leg bones; "
                        f"track it first or give a frame range")
    return frames


class RetargetJob(Job):
    """The baking of one armature's motion onto another, frame by frame (made by :func:`retarget`)."""

    def __init__(self, scene: bpy.types.Scene, src: bpy.types.Object, tgt: bpy.types.Object, plan: RetargetPlan,
                 frames: list[int], match_rest: bool) -> None:
        self.scene, self.src, self.tgt, self.plan, self.match_rest = scene, src, tgt, plan, match_rest
        self.frames_done: list[int] = []
        self.saved_frame = scene.frame_current
        self.total = len(frames)
        self.warnings = []
        self.items = self._poses(frames)

    def _poses(self, frames: list[int]):
        """Yield (frame, target bone -> matrix_basis) per frame (the scene is set to each frame to evaluate it)."""
        plan, src, tgt = self.plan, self.src, self.tgt
        roles = plan.source.roles
        root_parent = plan.target.armature.bone(plan.target.roles["pelvis"]).parent
        for f in frames:
            self.scene.frame_set(f)
            A = np.array(src.evaluated_get(bpy.context.evaluated_depsgraph_get()).matrix_world, dtype=np.float64)
            posed = read_pose_matrices(src, list(roles.values()))
            world = {r: A @ posed[b] for r, b in roles.items()}
            parent = read_pose_matrices(tgt, [root_parent])[root_parent] if root_parent else None
            yield f, retarget_pose(plan, world, root_parent_posed=parent).basis

    def consume(self, item) -> None:
        frame, basis = item
        write_pose_keyframes(self.tgt, basis, frame)
        self.frames_done.append(frame)

    def close(self, cancelled: bool) -> str | None:
        self.scene.frame_set(self.saved_frame)
        if not self.frames_done:
            return None
        offsets = {c: v for c, v in rest_offsets_deg(self.plan).items() if abs(v) >= _OFFSET_REPORT_DEG}
        note = ("; the target's rest pose differs, so its own angles read constant offsets: "
                + ", ".join(f"{c} {v:+.1f} deg" for c, v in offsets.items())) if offsets and self.match_rest else ""
        done = self.frames_done
        return (f"retargeted '{self.src.name}' onto '{self.tgt.name}': {len(done)} frames {done[0]}..{done[-1]}, "
                f"{len(self.plan.bones)} bones, pelvis moves scaled by {self.plan.leg_scale:.3f} (leg lengths){note}")


def retarget(scene: bpy.types.Scene, source: str, target: str, bone_map: str = "", source_bone_map: str = "",
             frame_start: int = 0, frame_end: int = 0, match_rest: bool = True) -> RetargetJob:
    """The job baking armature ``source``'s leg motion onto armature ``target`` (object names).

    Args:
        bone_map, source_bone_map: JSON {role: bone} files for a target / source whose bone names are not
            recognised.
        frame_start, frame_end: a frame range to key every frame of (both 0: the source's tracked frames,
            else its keyed frames; one 0: the scene's start / end).
        match_rest: pose the target's legs along the source's; off: add the source's rotations from its
            rest to the target's rest pose (an A-pose target keeps its spread).

    Raises:
        UserError naming what is wrong, before any key is written.
    """
    src = _armature(source, "source")
    tgt = _armature(target, "target")
    if src == tgt:
        raise UserError(f"source and target are the same armature '{src.name}'")
    try:
        src_arm, src_roles = _roles(src, source_bone_map)
        tgt_arm, tgt_roles = _roles(tgt, bone_map)
        plan = plan_retarget(src_arm, src_roles, tgt_arm, tgt_roles, match_rest=match_rest)
        check_writable(tgt, plan.bones)
    except RigError as exc:
        raise UserError(str(exc)) from None
    frames = _frames(scene, src, list(src_roles.values()), frame_start, frame_end)
    return RetargetJob(scene, src, tgt, plan, frames, match_rest)
