"""Generate takes of bodies, skirts and motions that no test or tuning run uses (for re-measuring the
must-show figures on unseen data), then track them with ``bench_tracker.py --takes``.

    .venv/bin/python bench/unseen_takes.py [--cache ~/.cache/drapecap-bench] [--frames 240] [--no-skirt]

tall: 1.84 m, long legs, a long wide skirt (16 x 40 mesh), CMU 131_03 (real mocap); short: 1.57 m, a short
skirt (12 x 56 mesh), Xia "strutting" (real mocap); both with four cameras on the paper's ring. heavy: 1.72 m,
wide hips and thick thighs, a knee-length skirt (14 x 48 mesh), CMU 131_01 (real mocap), seen by the "high"
layout (cameras 2.2-2.6 m up looking down, irregular azimuths, unequal lenses, about twice the ring's lens
distortion). Two subjects bent forward (the truth's pelvis tilted 30 deg): mid, 1.66 m in an
18 x 36 skirt, Xia "old" (95 frames) on the ring; slim, 1.76 m in a 14 x 44 skirt, Xia "angry" (a high-stepping stomp,
70 frames) on the high layout and on the ring. Petite, 1.60 m, Xia "depressed" (95 frames:
bent forward 20-42 deg, knees to 88) on the high layout, in a midi skirt (0.60 m, the hem below the knees) and in a
short one (0.42 m). On the "low" layout (wide lenses at and below the hips, strong radial and
some tangential distortion): broad, 1.80 m, narrow hips, a short skirt (0.44 m, 14 x 50 mesh), CMU 131_02 (real
mocap); average, 1.65 m in a 0.56 m skirt (15 x 52 mesh), Xia "neutral" 16 (75 frames). 640x480, lens distortion.
With --no-skirt the same takes without the skirt (names ending in ``_noskirt``). The BVH files are read from
../shared/data/mocap beside the checkout (not copied into the project).
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

MOCAP = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "mocap"


def unseen_settings(frames: int, skirt: bool = True) -> dict:
    """Take name -> TakeSettings of the unseen takes (``skirt=False``: the same takes without the skirt, their
    names ending in ``_noskirt``)."""
    from drapecap.sample_scenes.anthropometry import Anthropometry, SkirtSpec
    from drapecap.sample_scenes.generate import TakeSettings

    tall = Anthropometry(height=1.84, hip_width=0.36, thigh_length=0.47, shank_length=0.48, ankle_height=0.085,
                         foot_length=0.27, waist_girth=0.80, hip_girth=1.04, thigh_girth=0.60, knee_girth=0.40,
                         calf_girth=0.38, ankle_girth=0.24)
    short = Anthropometry(height=1.57, hip_width=0.32, thigh_length=0.38, shank_length=0.37, ankle_height=0.07,
                          foot_length=0.23, waist_girth=0.68, hip_girth=0.93, thigh_girth=0.52, knee_girth=0.35,
                          calf_girth=0.33, ankle_girth=0.21)
    heavy = Anthropometry(height=1.72, hip_width=0.38, thigh_length=0.43, shank_length=0.42, ankle_height=0.08,
                          foot_length=0.26, waist_girth=0.86, hip_girth=1.12, thigh_girth=0.66, knee_girth=0.41,
                          calf_girth=0.39, ankle_girth=0.24)
    mid = Anthropometry(height=1.66, hip_width=0.34, thigh_length=0.41, shank_length=0.40, ankle_height=0.075,
                        foot_length=0.25, waist_girth=0.74, hip_girth=1.00, thigh_girth=0.57, knee_girth=0.37,
                        calf_girth=0.35, ankle_girth=0.22)
    slim = Anthropometry(height=1.76, hip_width=0.33, thigh_length=0.45, shank_length=0.45, ankle_height=0.08,
                         foot_length=0.26, waist_girth=0.70, hip_girth=0.92, thigh_girth=0.50, knee_girth=0.35,
                         calf_girth=0.33, ankle_girth=0.21)
    petite = Anthropometry(height=1.60, hip_width=0.33, thigh_length=0.39, shank_length=0.38, ankle_height=0.07,
                           foot_length=0.235, waist_girth=0.72, hip_girth=0.97, thigh_girth=0.55, knee_girth=0.36,
                           calf_girth=0.34, ankle_girth=0.215)
    broad = Anthropometry(height=1.80, hip_width=0.33, thigh_length=0.46, shank_length=0.46, ankle_height=0.085,
                          foot_length=0.275, waist_girth=0.84, hip_girth=0.98, thigh_girth=0.56, knee_girth=0.39,
                          calf_girth=0.38, ankle_girth=0.235)
    average = Anthropometry(height=1.65, hip_width=0.35, thigh_length=0.40, shank_length=0.40, ankle_height=0.075,
                            foot_length=0.24, waist_girth=0.76, hip_girth=1.01, thigh_girth=0.58, knee_girth=0.37,
                            calf_girth=0.36, ankle_girth=0.22)
    depressed = f"bvh:{MOCAP / 'xia_depressed_13_000.bvh'}"
    slim_skirt = SkirtSpec(waist_circumference=0.74, hem_circumference=1.50, length=0.50, rings=14, columns=44)
    angry = f"bvh:{MOCAP / 'xia_angry_13_000.bvh'}"
    takes = {
        f"unseen_mid_old_{frames}f": TakeSettings(
            motion=f"bvh:{MOCAP / 'xia_old_13_000.bvh'}", frames=frames, distortion=True, body=mid,
            skirt_spec=SkirtSpec(waist_circumference=0.78, hem_circumference=1.60, length=0.58, rings=18, columns=36)),
        f"unseen_slim_angry_high_{frames}f": TakeSettings(motion=angry, frames=frames, distortion=True, layout="high",
                                                          body=slim, skirt_spec=slim_skirt),
        f"unseen_slim_angry_ring_{frames}f": TakeSettings(motion=angry, frames=frames, distortion=True, body=slim,
                                                          skirt_spec=slim_skirt),
        f"unseen_tall_131_03_{frames}f": TakeSettings(
            motion=f"bvh:{MOCAP / 'cmu_131_03.bvh'}", frames=frames, distortion=True, body=tall,
            skirt_spec=SkirtSpec(waist_circumference=0.84, hem_circumference=1.85, length=0.62, rings=16, columns=40)),
        f"unseen_short_strutting_{frames}f": TakeSettings(
            motion=f"bvh:{MOCAP / 'xia_strutting_01_000.bvh'}", frames=frames, distortion=True, body=short,
            skirt_spec=SkirtSpec(waist_circumference=0.72, hem_circumference=1.30, length=0.45, rings=12, columns=56)),
        f"unseen_petite_depressed_midi_high_{frames}f": TakeSettings(
            motion=depressed, frames=frames, distortion=True, layout="high", body=petite,
            skirt_spec=SkirtSpec(waist_circumference=0.76, hem_circumference=1.55, length=0.60, rings=16, columns=44)),
        f"unseen_petite_depressed_short_high_{frames}f": TakeSettings(
            motion=depressed, frames=frames, distortion=True, layout="high", body=petite,
            skirt_spec=SkirtSpec(waist_circumference=0.76, hem_circumference=1.40, length=0.42, rings=12, columns=44)),
        f"unseen_broad_low_131_02_{frames}f": TakeSettings(
            motion=f"bvh:{MOCAP / 'cmu_131_02.bvh'}", frames=frames, distortion=True, layout="low", body=broad,
            skirt_spec=SkirtSpec(waist_circumference=0.88, hem_circumference=1.45, length=0.44, rings=14, columns=50)),
        f"unseen_average_low_neutral_{frames}f": TakeSettings(
            motion=f"bvh:{MOCAP / 'xia_neutral_16_000.bvh'}", frames=frames, distortion=True, layout="low",
            body=average,
            skirt_spec=SkirtSpec(waist_circumference=0.80, hem_circumference=1.65, length=0.56, rings=15, columns=52)),
        f"unseen_heavy_high_131_01_{frames}f": TakeSettings(
            motion=f"bvh:{MOCAP / 'cmu_131_01.bvh'}", frames=frames, distortion=True, layout="high", body=heavy,
            skirt_spec=SkirtSpec(waist_circumference=0.90, hem_circumference=1.70, length=0.55, rings=14, columns=48)),
    }
    if skirt:
        return takes
    return {f"{name}_noskirt": replace(settings, skirt=False) for name, settings in takes.items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", type=Path, default=Path.home() / ".cache" / "drapecap-bench")
    ap.add_argument("--frames", type=int, default=240)
    ap.add_argument("--no-skirt", action="store_true", help="the same takes without the skirt (names *_noskirt)")
    args = ap.parse_args()
    from bench_tracker import cached_take  # beside this file

    for name, settings in unseen_settings(args.frames, not args.no_skirt).items():
        print(cached_take(args.cache / name, settings))


if __name__ == "__main__":
    main()
