"""Results of a tracked take: zero-phase curve clean-up, BVH export (Blender's exporter), angles as CSV.

Operators:
    ``drapecap.filter_curves``      low-pass the armature's pose-bone rotation / location keys in place.
    ``drapecap.export_bvh``         write the armature's motion with ``export_anim.bvh`` (works headless).
    ``drapecap.export_angles_csv``  the chain's anatomical angles on every tracked frame (core/take's writer).
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import bpy
import numpy as np

from ..core.angles import ANGLE_COLUMNS, pelvis_angles, pelvis_rotation
from ..core.filtering import (FilterError, consecutive_runs, filter_axis_angles, filter_quaternions,
                              min_run_length, zero_phase_lowpass)
from ..core.rig.bone_map import load_bone_map
from ..core.rig.errors import RigError
from ..core.take import write_angles_csv
from ..core.tracker.metrics import chain_angles_deg
from .rig_data import load_subject, read_chain_pose
from .track import PROP_CONFIDENCE

_BONE_PATH = re.compile(r'^pose\.bones\["(?P<bone>(?:[^"\\]|\\.)+)"\]\.'
                        r'(?P<prop>rotation_quaternion|rotation_axis_angle|rotation_euler|location)$')
_UNIT_PROPS = {"rotation_quaternion": filter_quaternions, "rotation_axis_angle": filter_axis_angles}


class ResultsError(Exception):
    """Bad input to a results operator: reported, nothing changed."""


# ---- helpers ------------------------------------------------------------------------------------
def _armature(context, name: str) -> bpy.types.Object:
    obj = bpy.data.objects.get(name) if name else context.active_object
    if obj is None:
        raise ResultsError(f"no object named '{name}'" if name else "no armature given and no active object")
    if obj.type != "ARMATURE":
        raise ResultsError(f"'{obj.name}' is not an armature (it is a {obj.type.lower()} object)")
    return obj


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
    """Frames keyed on the armature's ``drapecap_confidence`` curve (the frames the tracker produced)."""
    path = f'["{PROP_CONFIDENCE}"]'
    for fc in action_fcurves(obj):
        if fc.data_path == path:
            return sorted({int(round(k.co[0])) for k in fc.keyframe_points})
    return []


def _keys(fc) -> tuple[np.ndarray, np.ndarray]:
    co = np.empty(2 * len(fc.keyframe_points))
    fc.keyframe_points.foreach_get("co", co)
    co = co.reshape(-1, 2)
    return co[:, 0], co[:, 1]


def _set_values(fc, values: np.ndarray) -> None:
    """Move each key (and its handles with it) to the new value; frames and key count unchanged."""
    for k, v in zip(fc.keyframe_points, values):
        d = float(v) - k.co[1]
        k.co[1] = float(v)
        k.handle_left[1] += d
        k.handle_right[1] += d
    fc.update()


def filtered_curve_values(obj: bpy.types.Object, fps: float, cutoff_hz: float, order: int
                          ) -> tuple[list[tuple[object, np.ndarray]], int]:
    """(fcurve, new values) for every pose-bone rotation / location curve, and the number of runs too short to filter.

    Quaternion and axis-angle channels are filtered as a unit (their four curves must share frames).
    Raises ResultsError naming the bone and channel on inconsistent keys; nothing is written.
    """
    groups: dict[tuple[str, str], dict[int, object]] = {}
    for fc in action_fcurves(obj):
        m = _BONE_PATH.match(fc.data_path)
        if m and len(fc.keyframe_points):
            groups.setdefault((m["bone"], m["prop"]), {})[fc.array_index] = fc
    if not groups:
        raise ResultsError(f"armature '{obj.name}' has no keyed pose-bone rotation or location curves")
    out: list[tuple[object, np.ndarray]] = []
    short = 0
    for (bone, prop), by_index in sorted(groups.items()):
        where = f"armature '{obj.name}', bone '{bone}', {prop}"
        try:
            if prop in _UNIT_PROPS:
                if sorted(by_index) != [0, 1, 2, 3]:
                    raise ResultsError(f"{where}: keyed channels {sorted(by_index)}, need all four to filter "
                                       f"the rotation as a unit")
                curves = [by_index[i] for i in range(4)]
                keyed = [_keys(fc) for fc in curves]
                frames = keyed[0][0]
                if any(k[0].shape != frames.shape or not np.array_equal(k[0], frames) for k in keyed):
                    raise ResultsError(f"{where}: the four channels are keyed on different frames")
                new = _UNIT_PROPS[prop](np.column_stack([k[1] for k in keyed]), frames, fps, cutoff_hz, order)
                out += [(fc, new[:, i]) for i, fc in enumerate(curves)]
                runs = [consecutive_runs(frames)]
            else:
                runs = []
                for fc in by_index.values():
                    frames, values = _keys(fc)
                    out.append((fc, zero_phase_lowpass(values, frames, fps, cutoff_hz, order)))
                    runs.append(consecutive_runs(frames))
        except FilterError as exc:
            raise ResultsError(str(exc)) from None
        except ValueError as exc:  # frames not whole or not increasing
            raise ResultsError(f"{where}: {exc}") from None
        short += sum(r.stop - r.start < min_run_length(order) for rr in runs for r in rr)
    return out, short


def chain_angle_table(subject, poses: np.ndarray) -> dict[str, np.ndarray]:
    """Every ANGLE_COLUMNS column -> (F,) for chain poses (F, P): the chain's angles, the pelvis from its root.

    pelvis_x/y/z are the posed head of the pelvis bone (metres), yaw/tilt/list its world rotation from
    the rest pose (the rig is assumed to face -Y at rest). Columns the chain has no DoF for (knee
    adduction / internal rotation) are NaN.
    """
    out = {c: np.full(len(poses), np.nan) for c in ANGLE_COLUMNS}
    out.update(chain_angles_deg(subject, poses))
    head = subject.armature.head(subject.roles["pelvis"])
    rest = np.eye(4)
    rest[:3, :3] = pelvis_rotation(0.0, 0.0, 0.0)
    rest[:3, 3] = head
    pelvis = np.array([subject.bone_transforms(subject.chain.forward(p))["pelvis"] @ rest for p in poses])
    out.update(pelvis_angles(pelvis.reshape(-1, 4, 4)))
    return out


def _ensure_bvh_addon() -> None:
    """Enable Blender's bundled BVH add-on (io_anim_bvh) if its operators are not registered."""
    if "EXPORT_ANIM_OT_bvh" in dir(bpy.types):
        return
    import addon_utils

    addon_utils.enable("io_anim_bvh", default_set=False)
    if "EXPORT_ANIM_OT_bvh" not in dir(bpy.types):
        raise ResultsError("Blender's BVH add-on (io_anim_bvh) is not available; enable it in Preferences > Add-ons")


def _output_path(filepath: str, suffix: str) -> Path:
    if not filepath:
        raise ResultsError("no output file path given")
    path = Path(bpy.path.abspath(filepath))
    if path.suffix.lower() != suffix:
        path = Path(bpy.path.ensure_ext(str(path), suffix))
    if not path.parent.is_dir():
        raise ResultsError(f"{path}: folder {path.parent} does not exist")
    return path



def tracked_angle_table(context, arm: bpy.types.Object, bone_map_path: str = "") -> tuple[list[int], dict]:
    """The tracked frames and every angles-CSV column -> (F,) on them (the scene's frame is restored).

    Raises ResultsError when the armature has no tracked frames, RigError for a rig without legs.
    """
    frames = tracked_frames(arm)
    if not frames:
        raise ResultsError(f"armature '{arm.name}' has no tracked frames (no '{PROP_CONFIDENCE}' keys); track it first")
    bone_map = load_bone_map(bpy.path.abspath(bone_map_path)) if bone_map_path else None
    subject, _ = load_subject(arm, bone_map=bone_map)
    scene = context.scene
    current = scene.frame_current
    try:
        poses = np.array([read_chain_pose(arm, subject, frame=f) for f in frames])
    finally:
        scene.frame_set(current)
    return frames, chain_angle_table(subject, poses)


class _ResultsOperator:
    """execute() runs ``run``; a ResultsError, RigError or OSError is reported as an error and cancels."""

    def run(self, context) -> str:
        raise NotImplementedError

    def execute(self, context):
        try:
            message = self.run(context)
        except (ResultsError, RigError, OSError) as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        self.report({"INFO"}, message)
        return {"FINISHED"}


class _ExportOperator(_ResultsOperator):
    """In the UI, an export without a file path opens the file browser first."""

    def invoke(self, context, event):
        if not self.filepath and context.window is not None and not bpy.app.background:
            self.filepath = bpy.path.ensure_ext(bpy.path.clean_name(
                self.armature or getattr(context.active_object, "name", "drapecap")), self.filename_ext)
            context.window_manager.fileselect_add(self)
            return {"RUNNING_MODAL"}
        return self.execute(context)


# ---- operators ----------------------------------------------------------------------------------
class DRAPECAP_OT_filter_curves(_ResultsOperator, bpy.types.Operator):
    """Zero-phase low-pass of the armature's tracked bone curves (Butterworth, forward and backward): no time shift, keys stay on their frames"""

    bl_idname = "drapecap.filter_curves"
    bl_label = "Filter Curves"
    bl_options = {"REGISTER", "UNDO"}

    armature: bpy.props.StringProperty(name="Armature", description="Armature whose keys to filter (empty: active)")
    cutoff_hz: bpy.props.FloatProperty(name="Cut-off", default=6.0, min=0.01, soft_max=20.0, unit="NONE",
                                       description="Cut-off frequency in Hz (-3 dB of one pass)")
    order: bpy.props.IntProperty(name="Order", default=4, min=1, max=8,
                                 description="Butterworth order of one pass (run forward and backward)")

    def run(self, context) -> str:
        arm = _armature(context, self.armature)
        new, short = filtered_curve_values(arm, scene_fps(context.scene), self.cutoff_hz, self.order)
        for fc, values in new:
            _set_values(fc, values)
        context.view_layer.update()
        note = f"; {short} run(s) shorter than {min_run_length(self.order)} frames left as they were" if short else ""
        return f"filtered {len(new)} curves of '{arm.name}' at {self.cutoff_hz:g} Hz{note}"


class DRAPECAP_OT_export_bvh(_ExportOperator, bpy.types.Operator):
    """Export the armature's motion as BVH with Blender's own exporter"""

    bl_idname = "drapecap.export_bvh"
    bl_label = "Export BVH"
    filename_ext = ".bvh"

    filter_glob: bpy.props.StringProperty(default="*.bvh", options={"HIDDEN"})
    armature: bpy.props.StringProperty(name="Armature", description="Armature to export (empty: active)")
    filepath: bpy.props.StringProperty(name="File", subtype="FILE_PATH", description="BVH file to write")
    frame_start: bpy.props.IntProperty(name="Start", default=0, description="First frame (0: the scene's start)")
    frame_end: bpy.props.IntProperty(name="End", default=0, description="Last frame (0: the scene's end)")

    def run(self, context) -> str:
        arm = _armature(context, self.armature)
        path = _output_path(self.filepath, ".bvh")
        scene = context.scene
        start, end = self.frame_start or scene.frame_start, self.frame_end or scene.frame_end
        if end < start:
            raise ResultsError(f"frame range {start}..{end} is empty")
        if context.mode.startswith("EDIT"):
            raise ResultsError("leave Edit Mode first (the armature's bone data is not current)")
        _ensure_bvh_addon()
        partial = path.with_name(f".partial-{path.name}")
        layer = context.view_layer
        saved_active, saved_selected = layer.objects.active, [o for o in layer.objects if o.select_get()]
        frame = scene.frame_current
        try:
            for o in saved_selected:
                o.select_set(False)
            arm.select_set(True)
            layer.objects.active = arm
            with context.temp_override(active_object=arm, object=arm, selected_objects=[arm]):
                result = bpy.ops.export_anim.bvh(filepath=str(partial), frame_start=start, frame_end=end)
            if result != {"FINISHED"} or not partial.is_file():
                raise ResultsError(f"{path}: Blender's BVH exporter did not write the file ({result})")
            os.replace(partial, path)
        finally:
            partial.unlink(missing_ok=True)
            arm.select_set(False)
            for o in saved_selected:
                o.select_set(True)
            layer.objects.active = saved_active
            scene.frame_set(frame)
        return f"wrote {path} (frames {start}..{end})"


class DRAPECAP_OT_export_angles_csv(_ExportOperator, bpy.types.Operator):
    """Write the anatomical joint angles of every tracked frame as CSV (the take's angles.csv format)"""

    bl_idname = "drapecap.export_angles_csv"
    bl_label = "Export Angles CSV"
    filename_ext = ".csv"

    filter_glob: bpy.props.StringProperty(default="*.csv", options={"HIDDEN"})
    armature: bpy.props.StringProperty(name="Armature", description="Tracked armature (empty: active)")
    filepath: bpy.props.StringProperty(name="File", subtype="FILE_PATH", description="CSV file to write")
    bone_map: bpy.props.StringProperty(name="Bone Map", subtype="FILE_PATH",
                                       description="JSON {role: bone} for rigs whose bone names are not recognised")

    def run(self, context) -> str:
        arm = _armature(context, self.armature)
        path = _output_path(self.filepath, ".csv")
        frames, angles = tracked_angle_table(context, arm, self.bone_map)
        write_angles_csv(path, np.array(frames), scene_fps(context.scene), angles)
        return f"wrote {path} ({len(frames)} tracked frames)"


CLASSES = (DRAPECAP_OT_filter_curves, DRAPECAP_OT_export_bvh, DRAPECAP_OT_export_angles_csv)
