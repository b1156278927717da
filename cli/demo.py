"""``python -m drapecap demo`` (``make demo``): the main job on the bundled sample take.

Runs the batch pipeline (``cli/batch_steps.py``) on ``sample_scenes/demo_take`` (a synthetic walk in a skirt
filmed by four cameras, with ground truth): tracks it with the cloth model, bakes the armature's keyframes
and the skirt's point cache into ``OUT/tracked.blend``, writes BVH, FBX, angles CSV, the angle plot and
report and the overlays, and prints the accuracy against the truth and the time per frame. When the real Pose2Sim demo is beside the repository (``../shared/data``), it is also imported into
``OUT/pose2sim_demo.blend`` with its videos as camera backgrounds.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from .blender_session import exit_on_user_error, log, new_scene, report, save_blend
from .track import UP_AXIS

REPO = Path(__file__).resolve().parents[1]
DEMO_TAKE = REPO / "sample_scenes" / "demo_take"
POSE2SIM_DEMO = REPO / ".." / "shared" / "data" / "real" / "pose2sim_demo_singleperson"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default="out/demo", help="output folder")
    parser.add_argument("--take", default=str(DEMO_TAKE), help="the take to track")
    parser.add_argument("--frames", default="", help="A:B frames to track (default: the whole take)")
    parser.add_argument("--no-cloth", action="store_true", help="track without the cloth model (for comparison)")
    parser.add_argument("--pose2sim-demo", default=str(POSE2SIM_DEMO), help="the real Pose2Sim demo folder")


def run(args: argparse.Namespace) -> int:
    import bpy

    from ..adapters import custom_properties as props
    from ..adapters.camera_import import import_cameras
    from ..adapters.footage_import import import_footage
    from ..adapters.rig_data import load_subject, read_chain_pose
    from .batch import BatchSettings
    from .batch_steps import STEPS, TakeJob, run_steps
    from .evaluate import evaluate_poses, print_table

    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    take = Path(args.take).resolve()
    job = TakeJob(take=take, out=out, settings=BatchSettings(frames=args.frames, no_cloth=args.no_cloth).as_dict())
    log(f"demo: {take.name} -> {out} (steps: {', '.join(s.name for s in STEPS)})")
    status = run_steps(job)
    for name, what in status.items():
        log(f"demo: {name}: {what}")
    a, b = job.frames
    spec = job.spec
    if spec.get("truth_angles"):
        arm = bpy.data.objects[spec["armature"]]
        subject, _ = load_subject(arm)
        frames = list(range(a, b + 1))
        poses, ious = [], []
        for f in frames:
            poses.append(read_chain_pose(arm, subject, frame=f))  # sets the scene to frame f
            ious.append(1.0 - float(arm.get(props.SILHOUETTE_ERROR, np.nan)))
        row = evaluate_poses(subject, frames, np.array(poses), spec["truth_angles"])
        row.update(frames=len(frames), t_total=job.seconds_per_frame, iou=float(np.nanmean(ious)))
        print()
        model = "without the cloth model" if args.no_cloth else "with the cloth model (the skirt draped in the fit)"
        print(f"Accuracy of the baked armature against {Path(spec['truth_angles']).relative_to(take.parent)}, "
              f"tracked {model}; the subject wears a physically simulated skirt:")
        print_table({take.name: row}, stages=False)
    real = Path(args.pose2sim_demo).resolve()
    calibration = real / "calibration" / "Calib.qca.txt"
    if calibration.is_file():
        new_scene()
        with exit_on_user_error():
            import_cameras(bpy.context.scene, str(calibration), up_axis=UP_AXIS, report=report)
            import_footage(bpy.context.scene, directory=str(real / "videos"), report=report)
        log(f"demo: wrote {save_blend(out / 'pose2sim_demo.blend')} (real Pose2Sim rig and footage)")
    return 0
