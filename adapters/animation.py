"""An object's animation: its F-curves (legacy and layered actions), the frames tracked, keyed values."""

from __future__ import annotations

import bpy
import numpy as np

from . import custom_properties as props
from .jobs import UserError


def action_fcurves(obj: bpy.types.Object) -> list:
    """The F-curves animating ``obj``: legacy ``action.fcurves`` or the channelbag of its slot (layered actions)."""
    ad = obj.animation_data
    if ad is None or ad.action is None:
        return []
    action = ad.action
    if not hasattr(action, "layers"):
        return list(action.fcurves)
    slot = getattr(ad, "action_slot", None)
    return [fc for layer in action.layers for strip in layer.strips for bag in strip.channelbags
            if slot is None or bag.slot == slot for fc in bag.fcurves]


def scene_fps(scene: bpy.types.Scene) -> float:
    """Frames per second of the scene (``fps / fps_base``)."""
    return scene.render.fps / scene.render.fps_base


def tracked_frames(obj: bpy.types.Object) -> list[int]:
    """Frames keyed on the armature's ``custom_properties.CONFIDENCE`` curve (the frames the tracker produced)."""
    path = props.key_path(props.CONFIDENCE)
    for fc in action_fcurves(obj):
        if fc.data_path == path:
            return sorted({int(round(k.co[0])) for k in fc.keyframe_points})
    return []


def keyed_values(obj: bpy.types.Object, prop: str, frames: list[int]) -> np.ndarray | None:
    """(F,) values of the custom property ``prop``'s F-curve on ``frames``, or None when it is not animated."""
    path = props.key_path(prop)
    fc = next((fc for fc in action_fcurves(obj) if fc.data_path == path), None)
    return None if fc is None else np.array([fc.evaluate(f) for f in frames])


def keyed_frames(obj: bpy.types.Object, bones: list[str]) -> list[int]:
    """Frames with a key on any pose-bone channel of ``bones`` (sorted, whole frames)."""
    prefixes = tuple(obj.pose.bones[b].path_from_id() + "." for b in bones)
    return sorted({int(round(k.co[0])) for fc in action_fcurves(obj) if fc.data_path.startswith(prefixes)
                   for k in fc.keyframe_points})


def find_armature(context, name: str) -> bpy.types.Object:
    """The armature object named ``name`` (empty: the active object); UserError when it is not one."""
    obj = bpy.data.objects.get(name) if name else context.active_object
    if obj is None:
        raise UserError(f"no object named '{name}'" if name else "no armature given and no active object")
    if obj.type != "ARMATURE":
        raise UserError(f"'{obj.name}' is not an armature (it is a {obj.type.lower()} object)")
    return obj
