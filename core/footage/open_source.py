"""Open one camera's footage, video or image sequence, from its path."""

from __future__ import annotations

from pathlib import Path

from .footage_errors import FootageError
from .image_sequence import ImageSequenceSource, is_image_file
from .footage_source import FootageSource
from .video_source import VideoSource


def open_source(path: str | Path, offset: int = 0, fps: float | None = None,
                cache_size: int = 8) -> FootageSource:
    """A VideoSource for a file, an ImageSequenceSource for a folder or for one numbered image in it.

    ``offset`` (frames): take frame f reads footage index f - 1 + offset. ``fps`` overrides a
    video container's rate and gives an image sequence one (otherwise None).
    """
    path = Path(path)
    if not path.exists():
        raise FootageError(f"{path}: footage does not exist")
    if path.is_dir() or is_image_file(path):
        return ImageSequenceSource(path, offset=offset, fps=fps, cache_size=cache_size)
    return VideoSource(path, offset=offset, fps=fps, cache_size=cache_size)
