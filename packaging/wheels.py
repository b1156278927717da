"""The wheels bundled in the extension: pinned versions, a download cache outside the repo, tag matching.

Blender ships numpy, so it is never bundled; every other run-time dependency of the bundled packages
must be bundled too (checked from each wheel's METADATA).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path

from .platforms import PYTHONS, Platform

# Distributions bundled as wheels (numpy is Blender's own).
BUNDLED: tuple[str, ...] = ("scipy", "opencv-contrib-python-headless")
# Requirements of the bundled wheels that Blender itself provides.
PROVIDED_BY_BLENDER: frozenset[str] = frozenset({"numpy"})


class WheelDownloadError(RuntimeError):
    """pip could not provide a bundled wheel that is not in the cache (offline, or no such wheel)."""


def normalize(name: str) -> str:
    """PEP 503 name normalisation: ``Opencv_Contrib.Python`` -> ``opencv-contrib-python``."""
    return re.sub(r"[-_.]+", "-", name).lower()


def pins_from_requirements(path: Path, names: tuple[str, ...] = BUNDLED) -> dict[str, str]:
    """``{name: version}`` for ``names`` from a requirements file's ``name==version`` lines.

    ValueError naming the file and the package when one is missing or not pinned with ``==``.
    """
    pins: dict[str, str] = {}
    for raw in Path(path).read_text(encoding="utf-8").splitlines():
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        m = re.fullmatch(r"([A-Za-z0-9][A-Za-z0-9._-]*)\s*(?:\[[^\]]*\])?\s*(.*)", line)
        if m is None:
            continue
        pins[normalize(m.group(1))] = m.group(2).strip()
    out: dict[str, str] = {}
    for name in names:
        spec = pins.get(normalize(name))
        if spec is None:
            raise ValueError(f"{path}: no requirement for {name!r} (the bundled wheels follow its pins)")
        m = re.fullmatch(r"==\s*([A-Za-z0-9.+!_-]+)", spec)
        if m is None:
            raise ValueError(f"{path}: {name!r} must be pinned as '{name}==X.Y.Z', found {spec!r}")
        out[name] = m.group(1)
    return out


@dataclass(frozen=True)
class WheelName:
    """The fields of a wheel's file name ``{dist}-{version}(-{build})?-{python}-{abi}-{platform}.whl``."""

    dist: str
    version: str
    python_tags: tuple[str, ...]
    abi_tags: tuple[str, ...]
    platform_tags: tuple[str, ...]

    @classmethod
    def parse(cls, filename: str) -> WheelName:
        """ValueError naming the file when it does not follow the wheel naming spec."""
        if not filename.endswith(".whl"):
            raise ValueError(f"{filename}: not a wheel (no .whl suffix)")
        parts = filename[:-4].split("-")
        if not 5 <= len(parts) <= 6:
            raise ValueError(f"{filename}: wheel name must have 5 or 6 '-' separated fields, found {len(parts)}")
        python, abi, plat = (tuple(p.split(".")) for p in parts[-3:])
        return cls(normalize(parts[0]), parts[1], python, abi, plat)

    def serves(self, dist: str, version: str, cp_tag: str) -> bool:
        """True when this is ``dist==version`` and loads in the CPython ``cp_tag`` (``cp311``).

        A stable-ABI wheel (``cp37-abi3``) serves every CPython at or after its own tag.
        """
        if self.dist != normalize(dist) or self.version != version:
            return False
        if cp_tag in self.python_tags and cp_tag in self.abi_tags:
            return True
        want = int(cp_tag[2:])
        return "abi3" in self.abi_tags and any(
            t.startswith("cp3") and t[2:].isdigit() and int(t[2:]) <= want for t in self.python_tags
        )


def cache_root() -> Path:
    """``$XDG_CACHE_HOME/drapecap-wheels``, else ``~/.cache/drapecap-wheels`` (never inside the repo)."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "drapecap-wheels"


def cached_wheels(directory: Path, pins: dict[str, str], cp_tag: str) -> list[Path] | None:
    """The wheel in ``directory`` serving each pin for ``cp_tag``, or None when any is missing."""
    if not directory.is_dir():
        return None
    found: list[Path] = []
    for dist, version in pins.items():
        match = sorted(p for p in directory.glob("*.whl") if WheelName.parse(p.name).serves(dist, version, cp_tag))
        if not match:
            return None
        found.append(match[0])
    return found


def pip_download_command(platform: Platform, python: str, cp_tag: str, pins: dict[str, str], dest: Path) -> list[str]:
    """The ``pip download`` command for ``pins`` as binary wheels for one platform and CPython."""
    cmd = [sys.executable, "-m", "pip", "download", "--disable-pip-version-check", "--progress-bar", "off",
           "--only-binary=:all:", "--no-deps", "--implementation", "cp", "--python-version", python,
           "--abi", cp_tag, "--dest", str(dest)]
    for tag in platform.pip_tags:
        cmd += ["--platform", tag]
    return cmd + [f"{dist}=={version}" for dist, version in pins.items()]


def unbundled_requirements(wheel: Path) -> list[str]:
    """Run-time requirements in ``wheel``'s METADATA that are neither bundled nor provided by Blender."""
    with zipfile.ZipFile(wheel) as zf:
        meta = next((n for n in zf.namelist() if n.endswith(".dist-info/METADATA")), None)
        if meta is None:
            raise ValueError(f"{wheel}: no .dist-info/METADATA")
        text = zf.read(meta).decode("utf-8", "replace")
    missing = []
    for line in text.splitlines():
        if not line.startswith("Requires-Dist:"):
            continue
        req = line.split(":", 1)[1].strip()
        if re.search(r"\bextra\s*==", req):
            continue
        name = normalize(re.match(r"[A-Za-z0-9._-]+", req).group(0))
        if name not in PROVIDED_BY_BLENDER and name not in {normalize(b) for b in BUNDLED}:
            missing.append(req)
    return missing


def _download_into(directory: Path, cmd: list[str]) -> subprocess.CompletedProcess[str]:
    """Run a ``pip download`` command (its ``--dest`` replaced) into a private folder, then move each wheel
    into ``directory`` with an atomic rename, so concurrent builds never see a half-written wheel."""
    directory.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=".download-", dir=directory) as tmp:
        cmd = list(cmd)
        cmd[cmd.index("--dest") + 1] = tmp
        run = subprocess.run(cmd, capture_output=True, text=True)
        for wheel in Path(tmp).glob("*.whl"):
            os.replace(wheel, directory / wheel.name)
    return run


def ensure_wheels(platform: Platform, pins: dict[str, str], cache: Path | None = None) -> list[Path]:
    """Every bundled wheel for ``platform`` and each Python in :data:`PYTHONS`, downloading what is not cached.

    Returns the sorted, de-duplicated wheel paths (a stable-ABI wheel serves both Pythons).
    :class:`WheelDownloadError` naming the platform, Python and pins when pip cannot provide them;
    RuntimeError when a wheel needs a dependency that is neither bundled nor Blender's.
    """
    directory = (cache or cache_root()) / platform.name
    wheels: set[Path] = set()
    for python, cp_tag in PYTHONS:
        found = cached_wheels(directory, pins, cp_tag)
        if found is None:
            print(f"downloading wheels for {platform.name} / Python {python} into {directory}", flush=True)
            run = _download_into(directory, pip_download_command(platform, python, cp_tag, pins, Path()))
            found = cached_wheels(directory, pins, cp_tag)
            if run.returncode != 0 or found is None:
                raise WheelDownloadError(
                    f"pip could not download {pins} for {platform.name} / Python {python} "
                    f"(exit {run.returncode}):\n{run.stderr.strip()[-2000:]}"
                )
        wheels.update(found)
    for wheel in sorted(wheels):
        try:
            extra = unbundled_requirements(wheel)
        except zipfile.BadZipFile:
            raise RuntimeError(f"{wheel}: corrupt cached wheel; delete it and build again") from None
        if extra:
            raise RuntimeError(f"{wheel.name} needs {extra}, which is not bundled: add it to BUNDLED")
    return sorted(wheels)
