"""``python -m drapecap.packaging [--platform linux-x64 ...] [--out dist]``: build, check and validate the zips."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .build import REPO, build_packages, size_report
from .platforms import PLATFORMS
from .wheels import cache_root


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m drapecap.packaging", description=__doc__)
    parser.add_argument("--platform", action="append", choices=list(PLATFORMS),
                        help="platform to build (repeatable; default: all of them)")
    parser.add_argument("--out", type=Path, default=REPO / "dist", help="output folder for the zips")
    parser.add_argument("--cache", type=Path, default=None, help=f"wheel cache (default {cache_root()})")
    args = parser.parse_args(argv)
    try:
        built = build_packages(args.platform or list(PLATFORMS), args.out, cache=args.cache)
    except (RuntimeError, ValueError) as ex:
        print(f"packaging failed: {ex}", file=sys.stderr)
        return 1
    print(size_report(built))
    print("each zip passed blender_ext.py validate")
    return 0


if __name__ == "__main__":
    sys.exit(main())
