"""``python -m drapecap demo`` (``make demo``): the main job on the bundled sample.

Until the tracker lands this imports the real Pose2Sim demo rig (Qualisys calibration and four
videos from ``../shared/data``) into a .blend, with each video as its camera's background.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from .blender_session import log, new_scene, run_operator, save_blend

REPO = Path(__file__).resolve().parents[1]
POSE2SIM_DEMO = REPO / ".." / "shared" / "data" / "real" / "pose2sim_demo_singleperson"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default="out/demo", help="output folder")
    parser.add_argument("--pose2sim-demo", default=str(POSE2SIM_DEMO), help="the Pose2Sim demo folder")


def run(args: argparse.Namespace) -> int:
    import bpy

    start = time.perf_counter()
    demo = Path(args.pose2sim_demo).resolve()
    calibration = demo / "calibration" / "Calib.qca.txt"
    if not calibration.is_file():
        log(f"drapecap demo: {calibration} not found")
        return 1
    new_scene()
    run_operator(bpy.ops.drapecap.import_cameras, filepath=str(calibration))
    run_operator(bpy.ops.drapecap.import_footage, directory=str(demo / "videos"))
    scene = bpy.context.scene
    out = save_blend(Path(args.out) / "pose2sim_demo.blend")
    log(f"demo: {out}")
    log(f"  cameras: {', '.join(o.name for o in scene.objects if o.type == 'CAMERA')}")
    log(f"  frames {scene.frame_start}-{scene.frame_end} at {scene.render.fps / scene.render.fps_base:g} fps")
    log(f"  {time.perf_counter() - start:.1f} s")
    return 0
