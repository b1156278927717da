"""Running DrapeCap's operators from the command line with Blender as a Python module."""

from __future__ import annotations

import sys
from contextlib import contextmanager
from pathlib import Path

_registered = False


def ensure_registered() -> None:
    """Register the extension's classes in this Blender session once (no-op when already enabled)."""
    global _registered
    import bpy

    if _registered or hasattr(bpy.types.Scene, "drapecap"):
        _registered = True
        return
    from .. import register

    register()
    _registered = True


def new_scene() -> None:
    """Start from an empty file (factory settings, no default cube, camera or light)."""
    import bpy

    ensure_registered()
    # read_homefile keeps the preferences (and so an enabled extension); read_factory_settings would not
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)


def open_blend(path: str | Path) -> None:
    """Open a .blend as the current file (the extension stays registered)."""
    import bpy

    ensure_registered()
    path = Path(path)
    if not path.is_file():
        log(f"drapecap: {path}: no such .blend file")
        raise SystemExit(1)
    bpy.ops.wm.open_mainfile(filepath=str(path), load_ui=False)


def run_operator(op, **kwargs) -> set[str]:
    """Call ``op``; on an error report or cancel, print why and raise SystemExit(1).

    Blender prints the operator's info and warning reports itself in background mode.
    """
    try:
        result = op(**kwargs)
    except RuntimeError as exc:  # bpy.ops raises for an operator that reported an error
        print(f"drapecap: {exc}".rstrip(), file=sys.stderr, flush=True)
        raise SystemExit(1) from None
    if "FINISHED" not in result:
        print(f"drapecap: {op.idname_py()} was cancelled", file=sys.stderr, flush=True)
        raise SystemExit(1)
    return result


def save_blend(path: str | Path) -> Path:
    """Save the current file to ``path`` atomically (write beside, then rename)."""
    import bpy

    path = Path(path).resolve()
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.stem + ".partial.blend")
    with _caches_relative_to(path.parent):
        bpy.ops.wm.save_as_mainfile(filepath=str(tmp), check_existing=False, compress=False, copy=True)
    tmp.replace(path)
    return path


@contextmanager
def _caches_relative_to(folder: Path):
    """Mesh Cache files inside ``folder`` are stored relative to the saved .blend (the folder can move);
    the session keeps the absolute paths. Saving a copy remaps relative paths from the open file's folder
    to the copy's, so they are made relative to the open file (when there is one)."""
    import bpy

    changed = []
    for obj in bpy.data.objects:
        for mod in getattr(obj, "modifiers", []):
            if mod.type == "MESH_CACHE" and mod.filepath and not mod.filepath.startswith("//"):
                p = Path(mod.filepath).resolve()
                if p.is_relative_to(folder.resolve()):
                    changed.append((mod, mod.filepath))
                    mod.filepath = (bpy.path.relpath(str(p)) if bpy.data.filepath
                                    else "//" + p.relative_to(folder.resolve()).as_posix())
    try:
        yield
    finally:
        for mod, old in changed:
            mod.filepath = old


def log(message: str) -> None:
    print(message, flush=True)
    sys.stdout.flush()
