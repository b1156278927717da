"""``drapecap.import_footage``: per camera a video or image sequence, shown as its background."""

from __future__ import annotations

import json
import os
from pathlib import Path

import bpy

from ..core.footage import FootageError, match_footage, open_source, scan_footage_dir
from .scene_cameras import PROP_NAME, PROP_SIZE, is_drapecap_camera

PROP_FOOTAGE = "drapecap_footage"
PROP_OFFSET = "drapecap_offset"


def scene_cameras(scene: bpy.types.Scene) -> list[bpy.types.Object]:
    """DrapeCap camera objects in the scene, by name."""
    return sorted((o for o in scene.objects if is_drapecap_camera(o)), key=lambda o: o.name)


def plan_footage(scene, directory: str = "", explicit: dict[str, str] | None = None,
                 offsets: dict[str, int] | None = None) -> tuple[list[tuple], list[str]]:
    """Match and probe footage for every camera without touching the scene.

    Returns:
        plan: (camera object, FootageSource) per camera; warnings: human-readable strings.
    Raises:
        FootageError naming the camera or file when anything does not match or cannot be read.
    """
    cams = scene_cameras(scene)
    if not cams:
        raise FootageError("the scene has no DrapeCap cameras: import a calibration first")
    by_calib = {str(o.get(PROP_NAME, o.name)): o for o in cams}
    items = {i.camera: i for i in scene.drapecap.footage}
    explicit = dict(explicit or {})
    for obj in cams:
        item = items.get(obj.name)
        name = str(obj.get(PROP_NAME, obj.name))
        if item is not None and item.path and name not in explicit:
            explicit[name] = bpy.path.abspath(item.path)
    paths: list[Path] = []
    if directory:
        folder = Path(bpy.path.abspath(directory))
        if not folder.is_dir():
            raise FootageError(f"{folder}: footage folder does not exist")
        paths = list(scan_footage_dir(folder).values())
    match = match_footage(list(by_calib), paths, explicit=explicit or None)
    match.require_all()
    offsets = offsets or {}
    plan, warnings = [], []
    for name, obj in by_calib.items():
        item = items.get(obj.name)
        offset = int(offsets.get(name, item.offset if item is not None else obj.get(PROP_OFFSET, 0)))
        source = open_source(match.mapping[name], offset=offset)
        calib_size = tuple(int(v) for v in obj[PROP_SIZE])
        if tuple(source.size) != calib_size:
            warnings.append(
                f"camera '{name}': footage {Path(source.path).name} is {source.size[0]}x{source.size[1]} but the "
                f"calibration says {calib_size[0]}x{calib_size[1]}; kept the calibration (K unchanged) and read the "
                f"footage's pixels from the top-left corner of the calibrated image; the background is fitted")
        plan.append((obj, source))
    fps = {round(s.fps, 3) for _, s in plan if s.fps}
    if len(fps) > 1:
        warnings.append(f"cameras have different frame rates {sorted(fps)}; the scene uses the first camera's")
    return plan, warnings


def apply_footage(scene, plan: list[tuple]) -> tuple[int, float | None]:
    """Load the clips, set the camera backgrounds, the scene fps and the frame range."""
    frames, fps = [], None
    for obj, source in plan:
        path = os.path.abspath(str(_clip_file(source)))
        clip = bpy.data.movieclips.load(path, check_existing=True)
        clip.frame_start = 1 - source.offset
        cam = obj.data
        for bg in [b for b in cam.background_images if b.source == "MOVIE_CLIP"]:
            cam.background_images.remove(bg)
        bg = cam.background_images.new()
        bg.source = "MOVIE_CLIP"
        bg.clip = clip
        bg.frame_method = "FIT"
        bg.alpha = 1.0
        cam.show_background_images = True
        obj[PROP_FOOTAGE] = str(source.path)
        obj[PROP_OFFSET] = int(source.offset)
        frames.append(source.frame_count - source.offset)
        fps = fps or source.fps
        _remember_item(scene, obj.name, str(source.path), source.offset)
    if fps:
        base = max(1, round(fps))
        scene.render.fps = base
        scene.render.fps_base = base / fps
    n = max(1, min(frames))
    scene.frame_start, scene.frame_end = 1, n
    return n, fps


def _clip_file(source) -> Path:
    first = getattr(source, "files", None)
    return Path(first[0]) if first else Path(source.path)


def _remember_item(scene, camera: str, path: str, offset: int) -> None:
    items = scene.drapecap.footage
    item = next((i for i in items if i.camera == camera), None) or items.add()
    item.camera, item.path, item.offset = camera, path, offset


class DRAPECAP_OT_import_footage(bpy.types.Operator):
    """Load one video or image sequence per camera as that camera's background"""

    bl_idname = "drapecap.import_footage"
    bl_label = "Import Footage"
    bl_options = {"REGISTER", "UNDO"}

    directory: bpy.props.StringProperty(name="Folder", subtype="DIR_PATH",
                                        description="Folder with one video or image folder per camera")
    mapping: bpy.props.StringProperty(
        name="Mapping", description='JSON {"camera": "path"} for cameras whose footage is named differently')
    offsets: bpy.props.StringProperty(name="Offsets", description='JSON {"camera": frames}: per-camera frame offset')

    def invoke(self, context, event):
        if not self.directory:
            self.directory = context.scene.drapecap.footage_dir
        if self.directory or len(context.scene.drapecap.footage):
            return self.execute(context)
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def execute(self, context):
        try:
            explicit = json.loads(self.mapping) if self.mapping else None
            offsets = json.loads(self.offsets) if self.offsets else None
        except json.JSONDecodeError as exc:
            self.report({"ERROR"}, f"mapping/offsets is not valid JSON: {exc}")
            return {"CANCELLED"}
        try:
            plan, warnings = plan_footage(context.scene, self.directory, explicit, offsets)
        except (FootageError, OSError) as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        n, fps = apply_footage(context.scene, plan)
        if self.directory:
            context.scene.drapecap.footage_dir = self.directory
        for w in warnings:
            self.report({"WARNING"}, w)
        self.report({"INFO"}, f"Footage for {len(plan)} cameras: {n} frames at {fps or 'unknown'} fps")
        return {"FINISHED"}


CLASSES = (DRAPECAP_OT_import_footage,)
