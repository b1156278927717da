"""Segmentation against the truth: level-set masks vs the take's rendered ground-truth silhouettes.

    .venv/bin/python bench/bench_segmentation.py TAKE_DIR [TAKE_DIR ...] [--frames 10] \
        [--variant "plate_sigma_min=8,max_pixels=30000" ...]

For a few frames spread over each take, every camera's footage is segmented with the subject model posed at
the true pose (skirt draped) as the shape prior; the table gives the mean and lowest IoU with the silhouettes
rendered from truth.blend (sample_scenes.masks), per parameter variant, beside the plate difference's and the
prior's own IoU, and the milliseconds per view.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

from drapecap.core.threads import single_threaded_blas

single_threaded_blas()  # before numpy loads

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_tracker import parse_setting  # noqa: E402


def parse_variant(text: str) -> dict:
    """"a=1,b=2.5" -> {"a": 1, "b": 2.5}: LevelSetParams overrides, each cast to its field's type."""
    from drapecap.core.segmentation.params import LevelSetParams

    defaults = LevelSetParams()
    return dict(parse_setting(item, defaults) for item in text.split(",") if item)


def views_of(take: Path, n_frames: int) -> list[tuple]:
    """(image, plate, prior mask, truth mask) for every camera of ``n_frames`` frames spread over the take."""
    import bpy

    from drapecap.cli.track import prepare_scene, resolve_inputs
    from drapecap.core.take import read_manifest
    from drapecap.core.tracker.skirt_model import ClothState
    from drapecap.adapters.rig_data import load_subject, read_chain_pose
    from drapecap.adapters.track_session import build_session
    from drapecap.sample_scenes.masks import render_masks

    m = read_manifest(take)
    frames = sorted({int(f) for f in np.linspace(m.frames[0], m.frames[-1], n_frames + 2)[1:-1].round()})
    truth_masks = render_masks(take, frames)  # opens truth.blend
    arm = bpy.data.objects[m.armature]
    subject, _ = load_subject(arm)
    poses = {f: read_chain_pose(arm, subject, frame=f) for f in frames}
    spec = resolve_inputs(argparse.Namespace(take=str(take)))
    a, b = prepare_scene(spec, f"{frames[0]}:{frames[-1]}")
    session = build_session(bpy.context.scene, spec["armature"], spec["body"], a, b, skirt_name=spec.get("skirt", ""))
    model = session.model
    out = []
    for f in frames:
        posed = model.pose(poses[f], ClothState() if model.skirt is not None else None)
        images = session.read_images(f)
        for ci, cam in enumerate(session.cameras):
            out.append((images[ci], session.plates[ci], model.mask(posed, cam), truth_masks[(cam.name, f)]))
    session.close()
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("takes", nargs="+")
    p.add_argument("--frames", type=int, default=10, help="frames per take, spread evenly")
    p.add_argument("--variant", action="append", default=[], help="LevelSetParams overrides, a=1,b=2")
    a = p.parse_args(argv)

    from drapecap.core.correspondence import mask_iou
    from drapecap.core.segmentation import foreground_mask, segment_mask
    from drapecap.core.tracker.settings import TrackerSettings

    base = TrackerSettings()
    variants = [("default", {})] + [(v, parse_variant(v)) for v in a.variant]
    print(f"{'take':44s} {'variant':34s} {'mean IoU':>9s} {'min IoU':>8s} {'ms/view':>8s}")
    for take in map(Path, a.takes):
        data = views_of(take.resolve(), a.frames)
        rows = [("model at truth (prior)", [mask_iou(pr, t) for _, _, pr, t in data], 0.0),
                ("plate difference", [mask_iou(foreground_mask(im, pl), t) for im, pl, _, t in data], 0.0)]
        for name, overrides in variants:
            level_set = replace(base.segmentation.level_set, **overrides)
            t0 = time.perf_counter()
            ious = [mask_iou(segment_mask(im, pr, pl, level_set), t) for im, pl, pr, t in data]
            rows.append((name, ious, 1000 * (time.perf_counter() - t0) / len(data)))
        for name, ious, ms in rows:
            print(f"{take.name:44s} {name:34s} {np.mean(ious):9.4f} {np.min(ious):8.4f} {ms:8.1f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
