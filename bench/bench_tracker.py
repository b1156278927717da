"""Track synthetic takes and print accuracy against their truth and the time per frame per stage.

    .venv/bin/python bench/bench_tracker.py --generate walk,dance,knee_up,knee_bend --frames 240 [--no-skirt]
    .venv/bin/python bench/bench_tracker.py --takes TAKE_DIR [TAKE_DIR ...]

Generated takes are cached under ~/.cache/drapecap-bench (or --cache). Per take it prints the mean and
95th-percentile absolute error of knee flexion, hip flexion / abduction / rotation and ankle angles (both
legs pooled, degrees), the lost frames (knee error > 10 deg), the mean silhouette IoU and the mean seconds
per frame of every tracker stage.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

def generate(motions: list[str], frames: int, size: tuple[int, int], skirt: bool, cache: Path, noise: str | None,
             distortion: bool) -> list[Path]:
    from drapecap.sample_scenes.generate import TakeSettings, generate_take

    out = []
    for motion in motions:
        name = f"{motion.replace(':', '_').replace('/', '_')}_{frames}f_{size[0]}x{size[1]}" \
               f"{'_skirt' if skirt else '_noskirt'}{'_' + noise if noise else ''}{'_dist' if distortion else ''}"
        path = cache / name
        if not (path / "take.toml").is_file():
            print(f"generating {path} ...", flush=True)
            generate_take(path, TakeSettings(motion=motion, frames=frames, size=size, skirt=skirt, noise=noise,
                                             distortion=distortion), overwrite=True, progress=lambda m: None)
        out.append(path)
    return out


def bench_take(take: Path, frames: str, segmentation: bool, cloth: bool = True) -> dict:
    """Track one take with the core tracker (stage timings kept) and score it against its truth."""
    import bpy

    from drapecap.cli.evaluate import STAGES, evaluate_poses
    from drapecap.cli.track import prepare_scene, resolve_inputs
    from drapecap.core.tracker.settings import TrackerSettings
    from drapecap.core.tracker.track import track
    from drapecap.operators.track_session import build_session

    spec = resolve_inputs(argparse.Namespace(take=str(take)))
    a, b = prepare_scene(spec, frames)
    session = build_session(bpy.context.scene, spec["armature"], spec["body"], a, b,
                            skirt_name=spec.get("skirt", "") if cloth else "")
    results = []
    t0 = time.perf_counter()
    for r in track(session.model, session.cameras, session.read_images, session.frames,
                   TrackerSettings(segment=segmentation), plates=session.plates):
        results.append(r)
        print(f"  {take.name} frame {r.frame}: IoU {np.nanmean(r.iou):.3f}, {r.timings.get('total', 0):.2f} s",
              flush=True)
    wall = time.perf_counter() - t0
    session.close()
    out = evaluate_poses(session.subject, [r.frame for r in results], np.array([r.pose for r in results]),
                         spec["truth_angles"])
    out["iou"] = float(np.nanmean([r.iou for r in results]))
    out["frames"] = len(results)
    out["wall_s_per_frame"] = wall / max(1, len(results))
    for stage in STAGES:
        out[f"t_{stage}"] = float(np.mean([r.timings.get(stage, 0.0) for r in results]))
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--takes", nargs="*", default=[], help="existing take folders")
    p.add_argument("--generate", default="", help="comma-separated motions to generate (walk,dance,knee_up,knee_bend)")
    p.add_argument("--frames", type=int, default=240, help="frames per generated take")
    p.add_argument("--track", default="", help="A:B frames to track (default: the whole take)")
    p.add_argument("--size", default="640x480")
    p.add_argument("--skirt", action="store_true", help="generate takes with the physical skirt")
    p.add_argument("--noise", default=None, choices=[None, "pixels", "boxes", "corrupt"])
    p.add_argument("--no-distortion", action="store_true")
    p.add_argument("--no-segmentation", action="store_true", help="plate differences instead of level sets")
    p.add_argument("--cache", default=str(Path.home() / ".cache" / "drapecap-bench"))
    args = p.parse_args(argv)
    size = tuple(int(v) for v in args.size.split("x"))
    takes = [Path(t) for t in args.takes]
    if args.generate:
        takes += generate(args.generate.split(","), args.frames, size, args.skirt, Path(args.cache), args.noise,
                          not args.no_distortion)
    if not takes:
        p.error("nothing to benchmark: give --takes or --generate")
    rows = {}
    for take in takes:
        rows[take.name] = bench_take(take, args.track, not args.no_segmentation)
    from drapecap.cli.evaluate import print_table

    print()
    print_table(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
