"""Command line: ``python -m drapecap <command> ...`` and ``blender -b --command drapecap <command> ...``.

Each command is a module of this package with ``add_arguments(parser)`` and ``run(args) -> int``.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from typing import Sequence

COMMANDS: dict[str, str] = {
    "demo": "Run the main job on the bundled sample take",
    "import": "Import a calibration (and footage) into a new .blend",
    "synth": "Generate a synthetic ground-truth take",
    "track": "Track a take and bake the armature's motion",
    "batch": "Track, bake, export and overlay every take in a folder",
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="drapecap", description="DrapeCap: markerless capture of people in skirts")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, help_text in COMMANDS.items():
        try:
            module = importlib.import_module(f".{name}", __name__)
        except ModuleNotFoundError as exc:
            if exc.name != f"{__name__}.{name}":
                raise
            continue
        p = sub.add_parser(name, help=help_text, description=help_text)
        module.add_arguments(p)
        p.set_defaults(_module=module)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(list(sys.argv[1:] if argv is None else argv))
    if not getattr(args, "_module", None):
        parser.print_help()
        return 2
    return int(args._module.run(args) or 0)
