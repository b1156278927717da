"""FBX export of a tracked armature (and optionally its skinned meshes) with Blender's own exporter.

Operator:
    ``drapecap.export_fbx``  ``export_scene.fbx`` on the armature alone, animation baked over the tracked
                             frames only (first..last ``drapecap_confidence`` key), written atomically.
"""

from __future__ import annotations

import os
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

import bpy

from .results import ResultsError, _armature, _ExportOperator, _output_path, tracked_frames
from .track import PROP_CONFIDENCE


def _ensure_fbx_addon() -> None:
    """Enable Blender's bundled FBX add-on (io_scene_fbx) if its operators are not registered."""
    if "EXPORT_SCENE_OT_fbx" in dir(bpy.types):
        return
    import addon_utils

    addon_utils.enable("io_scene_fbx", default_set=False)
    if "EXPORT_SCENE_OT_fbx" not in dir(bpy.types):
        raise ResultsError("Blender's FBX add-on (io_scene_fbx) is not available; enable it in Preferences > Add-ons")


def skinned_meshes(arm: bpy.types.Object) -> list[bpy.types.Object]:
    """Mesh objects deformed by ``arm`` (an enabled Armature modifier pointing at it), sorted by name."""
    return sorted((o for o in bpy.data.objects if o.type == "MESH" and any(
        m.type == "ARMATURE" and m.object == arm and m.show_viewport for m in o.modifiers)), key=lambda o: o.name)


def export_range(arm: bpy.types.Object, frame_start: int, frame_end: int) -> tuple[int, int]:
    """The frames to bake: ``frame_start``/``frame_end`` where given (non-zero), else the tracked frames' span
    (FBX bakes every frame of the range: frames missing inside it are the curves' interpolation).

    Raises ResultsError when neither gives a frame or the range is empty.
    """
    frames = tracked_frames(arm)
    if not frames and not (frame_start and frame_end):
        raise ResultsError(f"armature '{arm.name}' has no tracked frames (no '{PROP_CONFIDENCE}' keys); "
                           f"track it first or give the frame range")
    start = frame_start or frames[0]
    end = frame_end or frames[-1]
    if end < start:
        raise ResultsError(f"frame range {start}..{end} is empty")
    return start, end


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


class DRAPECAP_OT_export_fbx(_ExportOperator, bpy.types.Operator):
    """Export the armature (and optionally its skinned meshes) with its animation on the tracked frames as FBX, with Blender's own exporter"""

    bl_idname = "drapecap.export_fbx"
    bl_label = "Export FBX"
    filename_ext = ".fbx"

    filter_glob: bpy.props.StringProperty(default="*.fbx", options={"HIDDEN"})
    armature: bpy.props.StringProperty(name="Armature", description="Armature to export (empty: active)")
    filepath: bpy.props.StringProperty(name="File", subtype="FILE_PATH", description="FBX file to write")
    include_meshes: bpy.props.BoolProperty(name="Skinned Meshes", default=False,
                                           description="Also export the meshes deformed by the armature")
    frame_start: bpy.props.IntProperty(name="Start", default=0,
                                       description="First frame (0: the first tracked frame)")
    frame_end: bpy.props.IntProperty(name="End", default=0, description="Last frame (0: the last tracked frame)")

    def run(self, context) -> str:
        arm = _armature(context, self.armature)
        path = _output_path(self.filepath, ".fbx")
        if arm.mode == "EDIT" or context.mode.startswith("EDIT"):
            raise ResultsError("leave Edit Mode first (the armature's bone data is not current)")
        start, end = export_range(arm, self.frame_start, self.frame_end)
        meshes = skinned_meshes(arm) if self.include_meshes else []
        _ensure_fbx_addon()
        partial = path.with_name(f".partial-{path.name}")
        try:
            with only_selected(context, [arm] + meshes):
                context.scene.frame_start, context.scene.frame_end = start, end
                result = bpy.ops.export_scene.fbx(
                    filepath=str(partial), use_selection=True,
                    object_types={"ARMATURE", "MESH"} if meshes else {"ARMATURE"},
                    add_leaf_bones=False, bake_anim=True, bake_anim_use_all_bones=True,
                    bake_anim_use_nla_strips=False, bake_anim_use_all_actions=False,
                    bake_anim_force_startend_keying=True, bake_anim_step=1.0, bake_anim_simplify_factor=0.0,
                    use_custom_props=True, path_mode="AUTO")
            if result != {"FINISHED"} or not partial.is_file():
                raise ResultsError(f"{path}: Blender's FBX exporter did not write the file ({result})")
            os.replace(partial, path)
        finally:
            Path(partial).unlink(missing_ok=True)
        with_meshes = f" with {len(meshes)} skinned mesh(es)" if meshes else ""
        tracked = set(tracked_frames(arm))
        between = sum(f not in tracked for f in range(start, end + 1)) if tracked else 0
        note = f"; {between} untracked frame(s) in the range are Blender's interpolation" if between else ""
        return f"wrote {path}{with_meshes} (frames {start}..{end}{note})"


CLASSES = (DRAPECAP_OT_export_fbx,)
