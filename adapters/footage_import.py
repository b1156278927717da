"""Footage for the scene's cameras: per camera a video or image sequence, matched by name, shown as its background."""

from __future__ import annotations

import os
from pathlib import Path

import bpy

from ..core.footage import FootageError, match_footage, open_source, scan_footage_dir
from . import custom_properties as props
from .jobs import Report, silent, user_errors
from .scene_cameras import scene_cameras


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
    by_calib = {str(o.get(props.CAMERA_NAME, o.name)): o for o in cams}
    items = {i.camera: i for i in scene.drapecap.footage}
    explicit = dict(explicit or {})
    for obj in cams:
        item = items.get(obj.name)
        name = str(obj.get(props.CAMERA_NAME, obj.name))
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
        offset = int(offsets.get(name, item.offset if item is not None else obj.get(props.FOOTAGE_OFFSET, 0)))
        source = open_source(match.mapping[name], offset=offset)
        calib_size = tuple(int(v) for v in obj[props.CAMERA_SIZE])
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
        obj[props.FOOTAGE] = str(source.path)
        obj[props.FOOTAGE_OFFSET] = int(source.offset)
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


def import_footage(scene: bpy.types.Scene, directory: str = "", mapping: dict[str, str] | None = None,
                   offsets: dict[str, int] | None = None, report: Report = silent) -> int:
    """Give every DrapeCap camera of ``scene`` its footage as its background; returns the scene's frame count.

    Args:
        directory: a folder with one video or image folder per camera, matched to the cameras by name.
        mapping: calibration camera name -> footage path, for footage named differently.
        offsets: calibration camera name -> the footage frame shown at scene frame 1.

    Sets the scene's frame rate (the first camera's) and frame range (the shortest footage). Raises
    UserError naming the camera or file, the scene unchanged, when anything does not match or cannot be read.
    """
    with user_errors(FootageError, OSError):
        plan, warnings = plan_footage(scene, directory, mapping, offsets)
    n, fps = apply_footage(scene, plan)
    if directory:
        scene.drapecap.footage_dir = directory
    for w in warnings:
        report("WARNING", w)
    report("INFO", f"Footage for {len(plan)} cameras: {n} frames at {fps or 'unknown'} fps")
    return n
