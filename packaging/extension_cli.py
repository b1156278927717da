"""Blender's own extension CLI (``blender_ext.py``, shipped inside the bpy module): locate, load, run."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from functools import cache
from pathlib import Path
from types import ModuleType

CLI_GLOB = "*/scripts/addons_core/bl_pkg/cli/blender_ext.py"


def blender_ext_path() -> Path:
    """``bpy/<version>/scripts/addons_core/bl_pkg/cli/blender_ext.py`` of the installed bpy (not imported)."""
    spec = importlib.util.find_spec("bpy")
    if spec is None or spec.origin is None:
        raise RuntimeError("the bpy module is not installed: it ships blender_ext.py, needed to build the zips")
    found = sorted(Path(spec.origin).parent.glob(CLI_GLOB))
    if not found:
        raise RuntimeError(f"no {CLI_GLOB} under {Path(spec.origin).parent}")
    return found[-1]


@cache
def blender_ext_module() -> ModuleType:
    """``blender_ext.py`` loaded as a module (for its path-pattern matcher), without running its CLI."""
    path = blender_ext_path()
    spec = importlib.util.spec_from_file_location("drapecap_blender_ext", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def run_blender_ext(*args: str) -> subprocess.CompletedProcess[str]:
    """Run ``blender_ext.py <args>`` with this Python; RuntimeError with its output when it fails."""
    cmd = [sys.executable, str(blender_ext_path()), *args]
    run = subprocess.run(cmd, capture_output=True, text=True)
    if run.returncode != 0:
        raise RuntimeError(f"blender_ext.py {' '.join(args)} failed (exit {run.returncode}):\n{run.stdout}{run.stderr}")
    return run


def validate(path: Path) -> str:
    """``blender_ext.py validate <path>`` (a source folder or a zip); returns its report."""
    return run_blender_ext("validate", str(path)).stdout.strip()


def build_split(source_dir: Path, output_dir: Path) -> str:
    """``blender_ext.py build --split-platforms``: one zip per manifest platform into ``output_dir``."""
    return run_blender_ext(
        "build", "--split-platforms", "--source-dir", str(source_dir), "--output-dir", str(output_dir)
    ).stdout.strip()
