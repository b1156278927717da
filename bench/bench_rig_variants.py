"""Track one take with the subject's rig as built, renamed to Mixamo and Rigify names, and with its knees
rolled so that they bend about their local Z axis; print each one's accuracy and how far its tracked angles
are from the original rig's.

    .venv/bin/python bench/bench_rig_variants.py --generate walk --frames 240
    .venv/bin/python bench/bench_rig_variants.py --takes TAKE_DIR [--track A:B] [--cloth on]

Variant takes (links to the original's footage, a changed subject.blend) are made under the cache folder.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from drapecap.core.threads import single_threaded_blas

single_threaded_blas()  # before numpy loads

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_tracker import bench_take, generate  # noqa: E402


def angle_difference(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> tuple[float, float]:
    """(mean, max) absolute difference in degrees over every angle column and frame of two trackings."""
    d = np.concatenate([np.abs(a[k] - b[k]) for k in a])
    return float(d.mean()), float(d.max())


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--takes", nargs="*", default=[], help="existing take folders")
    p.add_argument("--generate", default="", help="comma-separated motions to generate")
    p.add_argument("--frames", type=int, default=240)
    p.add_argument("--track", default="", help="A:B frames to track (default: the whole take)")
    p.add_argument("--size", default="640x480")
    p.add_argument("--cloth", choices=("on", "off"), default="off",
                   help="track skirt takes with the cloth model (its skirt hangs from the renamed pelvis bone)")
    p.add_argument("--cache", default=str(Path.home() / ".cache" / "drapecap-bench"))
    args = p.parse_args(argv)
    from drapecap.cli.evaluate import print_table
    from drapecap.sample_scenes.rig_variants import VARIANTS, make_variant_take

    cache = Path(args.cache)
    takes = [Path(t) for t in args.takes]
    if args.generate:
        takes += generate(args.generate.split(","), args.frames, tuple(int(v) for v in args.size.split("x")),
                          False, cache, None, True)
    if not takes:
        p.error("nothing to benchmark: give --takes or --generate")
    rows, diffs = {}, {}
    cloth = args.cloth == "on"
    for take in takes:
        base = bench_take(take, args.track, True, cloth=cloth, keep_angles=True)
        rows[take.name] = base
        for variant in VARIANTS:
            vtake = make_variant_take(take, cache / "rig_variants" / f"{take.name}_{variant}", variant)
            row = bench_take(vtake, args.track, True, cloth=cloth, keep_angles=True)
            rows[vtake.name] = row
            diffs[vtake.name] = angle_difference(row["angles"], base["angles"])
    print()
    print_table(rows, stages=False)
    print("\n| variant take | mean / max angle difference from the original rig (deg) |\n|---|---|")
    for name, (mean, worst) in diffs.items():
        print(f"| {name} | {mean:.2e} / {worst:.2e} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
