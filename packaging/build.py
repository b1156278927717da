"""``make package``: cached wheels -> staged source -> ``blender_ext.py build --split-platforms`` -> validated zips."""

from __future__ import annotations

import tempfile
import tomllib
import zipfile
from dataclasses import dataclass
from pathlib import Path

from .extension_cli import build_split, validate
from .platforms import platform_or_error
from .stage import MANIFEST, WHEELS_DIR, stage_source
from .wheels import ensure_wheels, pins_from_requirements

REPO = Path(__file__).resolve().parents[1]

# Never in a zip: development-only folders and files, caches, build output.
FORBIDDEN_TOP = ("tests/", "bench/", "sample_scenes/", "docs/", "packaging/", "out/", "build/", "dist/",
                 ".git", ".ci/", ".cache/", "Makefile", "pytest.ini", "requirements.txt")
FORBIDDEN_ANYWHERE = ("__pycache__/", ".venv")
FORBIDDEN_SUFFIXES = (".pyc", ".blend1", ".zip")


@dataclass(frozen=True)
class BuiltPackage:
    """One platform zip: its path, size in bytes, and the wheel file names inside it."""

    platform: str
    path: Path
    size: int
    wheels: tuple[str, ...]
    wheel_bytes: int


def zip_name(manifest_id: str, version: str, platform: str) -> str:
    """The file name ``build --split-platforms`` gives a platform's zip: ``drapecap-0.1.0-linux_x64.zip``."""
    return f"{manifest_id}-{version}-{platform.replace('-', '_')}.zip"


def zip_problems(names: list[str], expected_wheels: list[str]) -> list[str]:
    """What is wrong with a zip's listing ``names``: forbidden entries, missing files, other wheels than expected."""
    problems = [f"forbidden entry {n}" for n in names
                if n.startswith(FORBIDDEN_TOP) or any(f in n for f in FORBIDDEN_ANYWHERE) or n.endswith(FORBIDDEN_SUFFIXES)]
    for required in ("__init__.py", MANIFEST):
        if required not in names:
            problems.append(f"missing {required}")
    found = sorted(n[len(WHEELS_DIR) + 1:] for n in names if n.startswith(WHEELS_DIR + "/"))
    if found != sorted(expected_wheels):
        problems.append(f"wheels {found} differ from the expected {sorted(expected_wheels)}")
    return problems


def build_packages(platforms: list[str], out_dir: Path, *, repo: Path = REPO, cache: Path | None = None) -> list[BuiltPackage]:
    """Build, check and validate one zip per platform (``linux-x64`` ...) into ``out_dir``.

    RuntimeError naming the zip when its listing is wrong or ``blender_ext.py validate`` rejects it.
    """
    pins = pins_from_requirements(repo / "requirements.txt")
    per_platform = {p: ensure_wheels(platform_or_error(p), pins, cache) for p in platforms}
    all_wheels = sorted({w for ws in per_platform.values() for w in ws})
    meta = tomllib.loads((repo / MANIFEST).read_text(encoding="utf-8"))
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="drapecap-stage-") as tmp:
        stage = Path(tmp)
        stage_source(repo, stage, all_wheels, list(platforms))
        validate(stage)
        build_split(stage, out_dir)
    built = []
    for p in platforms:
        path = out_dir / zip_name(meta["id"], meta["version"], p)
        if not path.is_file():
            raise RuntimeError(f"{path}: blender_ext.py build did not write the {p} zip")
        expected = [w.name for w in per_platform[p]]
        with zipfile.ZipFile(path) as zf:
            names = zf.namelist()
            wheel_bytes = sum(i.compress_size for i in zf.infolist() if i.filename.startswith(WHEELS_DIR + "/"))
        if problems := zip_problems(names, expected):
            raise RuntimeError(f"{path}: " + "; ".join(problems))
        validate(path)
        built.append(BuiltPackage(p, path, path.stat().st_size, tuple(sorted(expected)), wheel_bytes))
    return built


def size_report(built: list[BuiltPackage]) -> str:
    """A table of each zip's size in MB, split into bundled wheels and the extension's own files."""
    mb = 1024 * 1024
    lines = [f"{'platform':<12} {'zip MB':>8} {'wheels MB':>10} {'own files kB':>13}  zip"]
    for b in built:
        lines.append(f"{b.platform:<12} {b.size / mb:8.1f} {b.wheel_bytes / mb:10.1f} "
                     f"{(b.size - b.wheel_bytes) / 1024:13.0f}  {b.path}")
    return "\n".join(lines)
