"""Files of a tracked armature: BVH and FBX with Blender's own exporters, the joint angles as CSV.

The exporters write the selected objects: :func:`only_selected` selects exactly the objects to export for
the call and restores the selection, the active object, the frame and the frame range afterwards. Each file
is written beside its final name and renamed when complete, so a failed export leaves no partial file.
"""

from __future__ import annotations

import os
from contextlib import contextmanager
from pathlib import Path
from typing import Callable, Iterator

import bpy
import numpy as np

from ..core.rig.errors import RigError
from ..core.take import write_angles_csv
from . import custom_properties as props
from .angle_table import tracked_angle_table
from .animation import find_armature, scene_fps, tracked_frames
from .jobs import Report, UserError, silent, user_errors


def output_path(filepath: str, suffix: str) -> Path:
    """The absolute path of ``filepath`` ("//" relative to the .blend) with ``suffix``; its folder must exist."""
    if not filepath:
        raise UserError("no output file path given")
    path = Path(bpy.path.abspath(filepath))
    if path.suffix.lower() != suffix:
        path = Path(bpy.path.ensure_ext(str(path), suffix))
    if not path.parent.is_dir():
        raise UserError(f"{path}: folder {path.parent} does not exist")
    return path


def _ensure_addon(module: str, operator_type: str, what: str) -> None:
    """Enable Blender's bundled add-on ``module`` if its operator ``operator_type`` is not registered."""
    if operator_type in dir(bpy.types):
        return
    import addon_utils

    addon_utils.enable(module, default_set=False)
    if operator_type not in dir(bpy.types):
        raise UserError(f"Blender's {what} add-on ({module}) is not available; enable it in Preferences > Add-ons")


@contextmanager
def only_selected(context, objects: list[bpy.types.Object]) -> Iterator[None]:
    """Select exactly ``objects`` (the first active) for the block; selection, active object, current
    frame, frame range and the first object's mode are restored afterwards."""
    layer, scene = context.view_layer, context.scene
    saved_active, saved_selected = layer.objects.active, [o for o in layer.objects if o.select_get()]
    saved_frames = scene.frame_current, scene.frame_start, scene.frame_end
    mode = objects[0].mode
    try:
        for o in saved_selected:
            o.select_set(False)
        for o in objects:
            o.select_set(True)
        layer.objects.active = objects[0]
        with context.temp_override(active_object=objects[0], object=objects[0], selected_objects=objects):
            yield
    finally:
        if objects[0].mode != mode and layer.objects.active == objects[0]:
            bpy.ops.object.mode_set(mode=mode)
        for o in objects:
            o.select_set(False)
        for o in saved_selected:
            o.select_set(True)
        layer.objects.active = saved_active
        scene.frame_start, scene.frame_end = saved_frames[1], saved_frames[2]
        scene.frame_set(saved_frames[0])


def _write_with_exporter(path: Path, what: str, export: Callable[[str], set[str]]) -> None:
    """Run ``export(partial_path)`` (a Blender exporter) and rename its file to ``path`` once it is complete."""
    partial = path.with_name(f".partial-{path.name}")
    try:
        result = export(str(partial))
        if result != {"FINISHED"} or not partial.is_file():
            raise UserError(f"{path}: Blender's {what} exporter did not write the file ({result})")
        os.replace(partial, path)
    finally:
        partial.unlink(missing_ok=True)


def export_bvh(context, armature: str, filepath: str, frame_start: int = 0, frame_end: int = 0,
               report: Report = silent) -> Path:
    """Write the armature's motion as BVH with ``export_anim.bvh`` (works headless); returns the file written.

    ``armature``: the armature object's name (empty: the active object); ``frame_start`` / ``frame_end``:
    the inclusive range (0: the scene's start / end). Raises UserError, nothing written, on bad input.
    """
    with user_errors(RigError, OSError):
        arm = find_armature(context, armature)
        path = output_path(filepath, ".bvh")
        scene = context.scene
        start, end = frame_start or scene.frame_start, frame_end or scene.frame_end
        if end < start:
            raise UserError(f"frame range {start}..{end} is empty")
        if context.mode.startswith("EDIT"):
            raise UserError("leave Edit Mode first (the armature's bone data is not current)")
        _ensure_addon("io_anim_bvh", "EXPORT_ANIM_OT_bvh", "BVH")
        with only_selected(context, [arm]):
            _write_with_exporter(path, "BVH", lambda partial: bpy.ops.export_anim.bvh(
                filepath=partial, frame_start=start, frame_end=end))
    report("INFO", f"wrote {path} (frames {start}..{end})")
    return path


def skinned_meshes(arm: bpy.types.Object) -> list[bpy.types.Object]:
    """Mesh objects deformed by ``arm`` (an enabled Armature modifier pointing at it), sorted by name."""
    return sorted((o for o in bpy.data.objects if o.type == "MESH" and any(
        m.type == "ARMATURE" and m.object == arm and m.show_viewport for m in o.modifiers)), key=lambda o: o.name)


def export_range(arm: bpy.types.Object, frame_start: int, frame_end: int) -> tuple[int, int]:
    """The frames to bake: ``frame_start``/``frame_end`` where given (non-zero), else the tracked frames' span
    (FBX bakes every frame of the range: frames missing inside it are the curves' interpolation).

    Raises UserError when neither gives a frame or the range is empty.
    """
    frames = tracked_frames(arm)
    if not frames and not (frame_start and frame_end):
        raise UserError(f"armature '{arm.name}' has no tracked frames (no '{props.CONFIDENCE}' keys); "
                        f"track it first or give the frame range")
    start = frame_start or frames[0]
    end = frame_end or frames[-1]
    if end < start:
        raise UserError(f"frame range {start}..{end} is empty")
    return start, end


def export_fbx(context, armature: str, filepath: str, include_meshes: bool = False, frame_start: int = 0,
               frame_end: int = 0, report: Report = silent) -> Path:
    """Write the armature (and with ``include_meshes`` the meshes it deforms) as FBX with ``export_scene.fbx``,
    the animation baked on every frame of ``export_range`` (default: the tracked frames' span); returns the file.

    Raises UserError, nothing written, on bad input.
    """
    with user_errors(RigError, OSError):
        arm = find_armature(context, armature)
        path = output_path(filepath, ".fbx")
        if arm.mode == "EDIT" or context.mode.startswith("EDIT"):
            raise UserError("leave Edit Mode first (the armature's bone data is not current)")
        start, end = export_range(arm, frame_start, frame_end)
        meshes = skinned_meshes(arm) if include_meshes else []
        _ensure_addon("io_scene_fbx", "EXPORT_SCENE_OT_fbx", "FBX")

        def export(partial: str) -> set[str]:
            context.scene.frame_start, context.scene.frame_end = start, end
            return bpy.ops.export_scene.fbx(
                filepath=partial, use_selection=True,
                object_types={"ARMATURE", "MESH"} if meshes else {"ARMATURE"},
                add_leaf_bones=False, bake_anim=True, bake_anim_use_all_bones=True,
                bake_anim_use_nla_strips=False, bake_anim_use_all_actions=False,
                bake_anim_force_startend_keying=True, bake_anim_step=1.0, bake_anim_simplify_factor=0.0,
                use_custom_props=True, path_mode="AUTO")

        with only_selected(context, [arm] + meshes):
            _write_with_exporter(path, "FBX", export)
    with_meshes = f" with {len(meshes)} skinned mesh(es)" if meshes else ""
    tracked = set(tracked_frames(arm))
    between = sum(f not in tracked for f in range(start, end + 1)) if tracked else 0
    note = f"; {between} untracked frame(s) in the range are Blender's interpolation" if between else ""
    report("INFO", f"wrote {path}{with_meshes} (frames {start}..{end}{note})")
    return path


def export_angles_csv(context, armature: str, filepath: str, bone_map: str = "", report: Report = silent) -> Path:
    """Write the chain's anatomical joint angles on every tracked frame as CSV (the take's angles.csv format).

    ``bone_map``: JSON {role: bone} file for rigs whose bone names are not recognised. Returns the file.
    """
    with user_errors(RigError, OSError):
        arm = find_armature(context, armature)
        path = output_path(filepath, ".csv")
        frames, angles = tracked_angle_table(context, arm, bone_map)
        write_angles_csv(path, np.array(frames), scene_fps(context.scene), angles)
    report("INFO", f"wrote {path} ({len(frames)} tracked frames)")
    return path
