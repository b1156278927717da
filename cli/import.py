"""``python -m drapecap import``: calibration (and footage) -> a new .blend."""

from __future__ import annotations

import argparse
import json

from .blender_session import exit_on_user_error, log, new_scene, report, save_blend


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--calibration", required=True, help="calibration file (any supported format)")
    parser.add_argument("--format", default="auto", help="calibration format (default: auto-detect)")
    parser.add_argument("--units", default="auto", choices=["auto", "m", "cm", "mm"])
    parser.add_argument("--up", default="+Z", choices=["+Z", "-Z", "+Y", "-Y", "+X", "-X"])
    parser.add_argument("--footage", default="", help="folder with one video or image folder per camera")
    parser.add_argument("--map", default="", help='JSON {"camera": "path"} for footage named differently')
    parser.add_argument("--out", required=True, help="the .blend to write")


def run(args: argparse.Namespace) -> int:
    import bpy

    from ..adapters.camera_import import import_cameras
    from ..adapters.footage_import import import_footage

    new_scene()
    mapping = json.loads(args.map) if args.map else None  # fail early on bad JSON
    scene = bpy.context.scene
    with exit_on_user_error():
        import_cameras(scene, args.calibration, calibration_format=args.format, units=args.units, up_axis=args.up,
                       report=report)
        if args.footage or args.map:
            import_footage(scene, directory=args.footage, mapping=mapping, report=report)
    path = save_blend(args.out)
    log(f"wrote {path}: {len([o for o in scene.objects if o.type == 'CAMERA'])} cameras, "
        f"frames {scene.frame_start}-{scene.frame_end} at {scene.render.fps / scene.render.fps_base:g} fps")
    return 0
