"""List a footage folder: one video per camera, or one image-sequence subfolder per camera."""

from __future__ import annotations

from pathlib import Path

from .footage_errors import FootageError
from .image_sequence import is_image_file
from .video_source import VIDEO_EXTENSIONS


def _has_images(folder: Path) -> bool:
    return any(p.is_file() and is_image_file(p) and not p.name.startswith(".") for p in folder.iterdir())


def scan_footage_dir(directory: str | Path) -> dict[str, Path]:
    """Footage entries of ``directory`` keyed by stem: video files and subfolders holding images.

    Hidden entries are skipped. FootageError when the folder does not exist, holds no footage, or
    two entries share a stem (e.g. cam01.mp4 and cam01.avi).
    """
    directory = Path(directory)
    if not directory.is_dir():
        raise FootageError(f"{directory}: footage folder does not exist")
    found: dict[str, Path] = {}
    for entry in sorted(directory.iterdir()):
        if entry.name.startswith("."):
            continue
        if entry.is_dir():
            if not _has_images(entry):
                continue
            key = entry.name
        elif entry.is_file() and entry.suffix.lower() in VIDEO_EXTENSIONS:
            key = entry.stem
        else:
            continue
        if key in found:
            raise FootageError(f"{directory}: {found[key].name} and {entry.name} are both footage "
                               f"named {key!r}")
        found[key] = entry
    if not found:
        hint = (" (it holds images itself: open it as one camera's image sequence)"
                if _has_images(directory) else "")
        raise FootageError(f"{directory}: no videos ({', '.join(VIDEO_EXTENSIONS)}) or image-sequence "
                           f"subfolders{hint}")
    return found
