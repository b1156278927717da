"""The command line's Blender session (Blender as a Python module): files, registration, reports and exits."""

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


def report(level: str, message: str) -> None:
    """The command line's Report for the adapters' functions: errors on stderr, the rest on stdout."""
    if level == "ERROR":
        print(f"drapecap: {message}", file=sys.stderr, flush=True)
    else:
        log(f"drapecap: {message}" if level == "INFO" else f"drapecap: {level.lower()}: {message}")


@contextmanager
def exit_on_user_error():
    """Print a ``UserError`` raised in the block (bad input, nothing changed) and exit with status 1."""
    from ..adapters.jobs import UserError

    try:
        yield
    except UserError as exc:
        print(f"drapecap: {exc}", file=sys.stderr, flush=True)
        raise SystemExit(1) from None


def run_job_or_exit(job, what: str) -> None:
    """Run an adapters job to the end (:func:`..adapters.jobs.run_job`); SystemExit(1) when it failed or was
    cancelled (Ctrl-C; the results so far are kept), the reason on stderr."""
    from ..adapters.jobs import JobRunner

    runner = JobRunner(job, report)
    if not runner.run():
        if not runner.failed:
            print(f"drapecap: {what} was cancelled", file=sys.stderr, flush=True)
        raise SystemExit(1)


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
