"""``python -m drapecap demo`` (``make demo``): the main job on the bundled sample take.

Tracks ``sample_scenes/demo_take`` (a synthetic walk filmed by four cameras, with ground truth), bakes the
armature's keyframes into ``OUT/tracked.blend`` and prints the accuracy against the truth and the time per
frame. When the real Pose2Sim demo is beside the repository (``../shared/data``), it is also imported into
``OUT/pose2sim_demo.blend`` with its videos as camera backgrounds.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from .blender_session import log, new_scene, run_operator, save_blend

REPO = Path(__file__).resolve().parents[1]
DEMO_TAKE = REPO / "sample_scenes" / "demo_take"
POSE2SIM_DEMO = REPO / ".." / "shared" / "data" / "real" / "pose2sim_demo_singleperson"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default="out/demo", help="output folder")
    parser.add_argument("--take", default=str(DEMO_TAKE), help="the take to track")
    parser.add_argument("--frames", default="", help="A:B frames to track (default: the whole take)")
    parser.add_argument("--pose2sim-demo", default=str(POSE2SIM_DEMO), help="the real Pose2Sim demo folder")


def run(args: argparse.Namespace) -> int:
    import bpy

    from ..operators.rig_data import load_subject, read_chain_pose
    from .evaluate import evaluate_poses, print_table
    from .track import prepare_scene, resolve_inputs

    out = Path(args.out)
    take = Path(args.take).resolve()
    spec = resolve_inputs(argparse.Namespace(take=str(take)))
    a, b = prepare_scene(spec, args.frames)
    log(f"demo: tracking {take.name}, frames {a}-{b}")
    start = time.perf_counter()
    run_operator(bpy.ops.drapecap.track, armature=spec["armature"], body=spec["body"], frame_start=a, frame_end=b)
    seconds = (time.perf_counter() - start) / (b - a + 1)
    path = save_blend(out / "tracked.blend")
    log(f"demo: wrote {path}")
    if spec.get("truth_angles"):
        arm = bpy.data.objects[spec["armature"]]
        subject, _ = load_subject(arm)
        frames = list(range(a, b + 1))
        poses, ious = [], []
        for f in frames:
            poses.append(read_chain_pose(arm, subject, frame=f))  # sets the scene to frame f
            ious.append(1.0 - float(arm.get("drapecap_silhouette_error", np.nan)))
        row = evaluate_poses(subject, frames, np.array(poses), spec["truth_angles"])
        row.update(frames=len(frames), t_total=seconds, iou=float(np.nanmean(ious)))
        print()
        print(f"Accuracy of the baked armature against {Path(spec['truth_angles']).relative_to(take.parent)} "
              f"(no cloth model yet; the subject wears a skirt):")
        print_table({take.name: row}, stages=False)
    real = Path(args.pose2sim_demo).resolve()
    calibration = real / "calibration" / "Calib.qca.txt"
    if calibration.is_file():
        new_scene()
        run_operator(bpy.ops.drapecap.import_cameras, filepath=str(calibration))
        run_operator(bpy.ops.drapecap.import_footage, directory=str(real / "videos"))
        log(f"demo: wrote {save_blend(out / 'pose2sim_demo.blend')} (real Pose2Sim rig and footage)")
    return 0
