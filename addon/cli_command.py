"""``blender -b --command drapecap <command> ...``: the same command line as ``python -m drapecap``."""

from __future__ import annotations

import bpy

_handle = None


def _run(argv: list[str]) -> int:
    from ..cli import main

    try:
        return main(argv)
    except SystemExit as exc:  # argparse and the commands exit with a status
        return int(exc.code or 0) if isinstance(exc.code, int) else 1


def register_extra() -> None:
    global _handle
    if hasattr(bpy.utils, "register_cli_command") and _handle is None:
        _handle = bpy.utils.register_cli_command("drapecap", _run)


def unregister_extra() -> None:
    global _handle
    if _handle is not None:
        bpy.utils.unregister_cli_command(_handle)
        _handle = None
