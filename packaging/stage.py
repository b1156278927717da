"""A build folder: the extension's files (as the manifest's excludes leave them), its wheels, a generated manifest.

The repository's own ``blender_manifest.toml`` is never edited: ``platforms``/``wheels`` only exist in the
staged copy, so ``blender_ext.py build`` runs on the stage.
"""

from __future__ import annotations

import os
import shutil
import tomllib
from pathlib import Path

from .extension_cli import blender_ext_module
from .manifest import manifest_with_wheels

MANIFEST = "blender_manifest.toml"
WHEELS_DIR = "wheels"


def exclude_patterns(repo: Path) -> list[str]:
    """The manifest's ``[build] paths_exclude_pattern`` (ValueError naming the file when absent)."""
    path = repo / MANIFEST
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    patterns = data.get("build", {}).get("paths_exclude_pattern")
    if not isinstance(patterns, list) or not patterns:
        raise ValueError(f"{path}: [build] paths_exclude_pattern must list what the zip leaves out")
    return patterns


def is_venv(path: Path) -> bool:
    """True for a Python virtual environment folder (never part of the extension, whatever its name)."""
    return (path / "pyvenv.cfg").is_file()


def source_files(repo: Path) -> list[str]:
    """Repo-relative paths (forward slashes) the build keeps: not excluded, not symlinks, not in a venv."""
    matcher = blender_ext_module().PathPatternMatch(exclude_patterns(repo))
    keep: list[str] = []

    def walk(directory: Path) -> None:
        for entry in sorted(os.scandir(directory), key=lambda e: e.name):
            if entry.is_symlink():
                continue
            rel = Path(entry.path).relative_to(repo).as_posix()
            if entry.is_dir():
                if not matcher.test_path(rel + "/") and not is_venv(Path(entry.path)):
                    walk(Path(entry.path))
            elif entry.is_file() and rel != MANIFEST and not matcher.test_path(rel):
                keep.append(rel)

    walk(repo)
    return keep


def _link_or_copy(src: Path, dst: Path) -> None:
    """Hard-link ``src`` (a cached wheel) to ``dst``, copying when the file systems differ."""
    dst.parent.mkdir(parents=True, exist_ok=True)
    try:
        os.link(src, dst)
    except OSError:
        shutil.copy2(src, dst)


def stage_source(repo: Path, stage: Path, wheels: list[Path], platforms: list[str]) -> list[str]:
    """Fill the empty folder ``stage`` for a build of ``platforms``; returns the manifest's wheel paths.

    Source files are copied; wheels go to ``stage/wheels/`` (hard links to the cache where possible); the manifest gets
    ``platforms`` and ``wheels = ["./wheels/<name>.whl", ...]``.
    """
    if stage.exists() and any(stage.iterdir()):
        raise ValueError(f"{stage}: stage folder must be empty")
    for rel in source_files(repo):
        (stage / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(repo / rel, stage / rel)  # copies, so nothing written to the stage can reach the repo
    names = sorted({w.name for w in wheels})
    if len(names) != len(wheels):
        raise ValueError(f"two wheels share a file name: {sorted(str(w) for w in wheels)}")
    for wheel in wheels:
        _link_or_copy(wheel, stage / WHEELS_DIR / wheel.name)
    wheels_rel = [f"./{WHEELS_DIR}/{name}" for name in names]
    source = (repo / MANIFEST).read_text(encoding="utf-8")
    text = manifest_with_wheels(source, wheels_rel, platforms, name=str(repo / MANIFEST))
    (stage / MANIFEST).write_text(text, encoding="utf-8")
    return wheels_rel
