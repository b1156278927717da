"""``python -m drapecap synth``: generate a synthetic ground-truth take (sample_scenes.generate)."""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path

MOTIONS = ("walk", "dance", "knee_up", "knee_bend")
NOISES = ("pixels", "boxes", "corrupt")
# the keys of sample_scenes.rig.LAYOUTS, spelled here: importing it pulls OpenCV into every command's start-up
LAYOUTS = ("ring", "high", "low")


def _motion(value: str) -> str:
    if value in MOTIONS:
        return value
    if value.startswith("bvh:"):
        path = Path(value[4:])
        if not value[4:]:
            raise argparse.ArgumentTypeError("bvh: needs a path, e.g. bvh:../shared/data/mocap/cmu_131_02.bvh")
        if not path.is_file():
            raise argparse.ArgumentTypeError(f"BVH file not found or not a file: {path}")
        try:
            with path.open("rb") as f:
                f.read(1)
        except OSError as exc:
            raise argparse.ArgumentTypeError(f"BVH file {path} is unreadable: {exc.strerror}") from None
        return f"bvh:{path}"
    raise argparse.ArgumentTypeError(f"unknown motion {value!r}; choose one of {', '.join(MOTIONS)} or bvh:PATH")


def _size(value: str) -> tuple[int, int]:
    m = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", value)
    if not m:
        raise argparse.ArgumentTypeError(f"size must look like 640x480, got {value!r}")
    w, h = int(m.group(1)), int(m.group(2))
    if w < 16 or h < 16 or w > 8192 or h > 8192:
        raise argparse.ArgumentTypeError(f"size {w}x{h} is outside 16..8192 pixels")
    return w, h


def _frames(value: str) -> int:
    try:
        n = int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"frames must be a whole number, got {value!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"frames must be >= 1, got {n}")
    return n


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--motion", type=_motion, default="walk", metavar="walk|dance|knee_up|knee_bend|bvh:PATH",
                        help="the subject's motion (default walk)")
    parser.add_argument("--frames", type=_frames, default=240, help="take length at 60 fps (default 240)")
    parser.add_argument("--size", type=_size, default=(640, 480), metavar="WxH", help="footage size (default 640x480)")
    parser.add_argument("--no-skirt", action="store_true", help="the no-skirt variant (legs only)")
    parser.add_argument("--noise", choices=NOISES, default=None,
                        help="degrade the footage: 25%% random pixels, random grey boxes, or a few corrupted frames")
    parser.add_argument("--distortion", action="store_true", help="lens distortion on the footage (radial; tangential too on the low layout)")
    parser.add_argument("--layout", choices=LAYOUTS, default="ring",
                        help="camera layout: the paper's ring at hip height (default), high cameras looking down "
                             "at irregular azimuths with unequal lenses, or low wide-angle cameras at and below the "
                             "hips with strong distortion")
    parser.add_argument("--seed", type=int, default=0, help="seed of the degradations (default 0)")
    parser.add_argument("--preroll", type=int, default=60, help="cloth settling frames before the take (default 60)")
    parser.add_argument("--overwrite", action="store_true", help="replace an existing take folder")
    parser.add_argument("--out", type=Path, required=True, help="the take folder to create")


def run(args: argparse.Namespace) -> int:
    out: Path = args.out
    if out.exists() and not args.overwrite:
        print(f"drapecap synth: error: {out} already exists (pass --overwrite to replace it)", file=sys.stderr)
        return 2
    if args.preroll < 0:
        print(f"drapecap synth: error: --preroll must be >= 0, got {args.preroll}", file=sys.stderr)
        return 2
    from ..sample_scenes.generate import TakeSettings, generate_take
    from ..sample_scenes.motions import MotionError

    settings = TakeSettings(motion=args.motion, frames=args.frames, size=tuple(args.size), skirt=not args.no_skirt,
                            noise=args.noise, distortion=args.distortion, layout=args.layout, seed=args.seed,
                            preroll=args.preroll)
    t0 = time.perf_counter()

    def progress(msg: str) -> None:
        print(f"[synth {time.perf_counter() - t0:7.1f} s] {msg}", flush=True)

    try:
        generate_take(out, settings, overwrite=args.overwrite, progress=progress)
    except (MotionError, ValueError, FileExistsError) as exc:
        print(f"drapecap synth: error: {exc}", file=sys.stderr)
        return 2
    return 0
