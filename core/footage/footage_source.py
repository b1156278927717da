"""Common base of one camera's footage: probing, range checks, frame cache, take-frame offset."""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from pathlib import Path

import numpy as np

from .frame_cache import FrameCache
from .footage_errors import FootageError


def check_int(value: object, what: str, path: Path) -> int:
    """``value`` as an int (Python or numpy integer, or an integral float); FootageError otherwise."""
    if isinstance(value, bool):
        raise FootageError(f"{path}: {what} must be an integer, got {value!r}")
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)) and float(value).is_integer():
        return int(value)
    raise FootageError(f"{path}: {what} must be an integer, got {value!r}")


def check_fps(fps: float | None, path: Path) -> float | None:
    """A positive finite fps or None; FootageError otherwise."""
    if fps is None:
        return None
    try:
        value = float(fps)
    except (TypeError, ValueError):
        raise FootageError(f"{path}: fps must be a number, got {fps!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise FootageError(f"{path}: fps must be positive, got {fps!r}")
    return value


class FootageSource(ABC):
    """One camera's footage: a video or an image sequence.

    Attributes:
        path: the video file or image folder.
        frame_count: number of frames (footage indices 0 .. frame_count - 1).
        fps: frames per second, or None when unknown.
        size: (width, height) in pixels.
        offset: frames; take frame f (1-based) is footage index ``f - 1 + offset``.
        cache: the LRU cache of decoded frames (``cache.hits``, ``cache.misses``).

    Frames are (H, W, 3) uint8 **RGB** (OpenCV decodes BGR; sources convert) and read-only
    (they are shared with the cache: copy before modifying).
    """

    def __init__(self, path: Path, frame_count: int, fps: float | None, size: tuple[int, int],
                 offset: int = 0, cache_size: int = 8) -> None:
        self.path = Path(path)
        self.frame_count = int(frame_count)
        self.fps = check_fps(fps, self.path)
        self.size = (int(size[0]), int(size[1]))
        self.offset = check_int(offset, "offset", self.path)
        try:
            self.cache = FrameCache(cache_size)
        except ValueError as exc:
            raise FootageError(f"{self.path}: {exc}") from None

    # ---- reading ------------------------------------------------------------------------------
    def read(self, index: int) -> np.ndarray:
        """(H, W, 3) uint8 RGB frame at 0-based footage ``index``; FootageError when out of range."""
        index = check_int(index, "frame index", self.path)
        if not 0 <= index < self.frame_count:
            raise FootageError(f"{self.path}: frame index {index} out of range "
                               f"0..{self.frame_count - 1} ({self.frame_count} frames)")
        frame = self.cache.get(index)
        if frame is not None:
            return frame
        frame = self._decode(index)
        if frame.shape != (self.size[1], self.size[0], 3):
            raise FootageError(f"{self._frame_name(index)}: frame is {frame.shape[1]}x{frame.shape[0]}, "
                               f"the footage is {self.size[0]}x{self.size[1]}")
        frame.setflags(write=False)
        self.cache.put(index, frame)
        return frame

    def index_of_take_frame(self, frame: int) -> int:
        """Footage index of 1-based take ``frame``: ``frame - 1 + offset``."""
        return check_int(frame, "take frame", self.path) - 1 + self.offset

    def read_take_frame(self, frame: int) -> np.ndarray:
        """(H, W, 3) uint8 RGB frame for 1-based take ``frame`` (see ``offset``)."""
        index = self.index_of_take_frame(frame)
        if not 0 <= index < self.frame_count:
            first, last = self.take_frame_range
            raise FootageError(f"{self.path}: take frame {frame} (offset {self.offset}) is footage index "
                               f"{index}, outside the footage; readable take frames are {first}..{last}")
        return self.read(index)

    @property
    def take_frame_range(self) -> tuple[int, int]:
        """(first, last) inclusive 1-based take frames this source can read (last < first: none)."""
        return max(1, 1 - self.offset), self.frame_count - self.offset

    # ---- lifetime -----------------------------------------------------------------------------
    def close(self) -> None:
        """Release decoder resources and cached frames; reading again reopens where needed."""
        self.cache.clear()

    def __enter__(self) -> "FootageSource":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        fps = "?" if self.fps is None else f"{self.fps:g}"
        return (f"{type(self).__name__}({str(self.path)!r}, {self.frame_count} frames, "
                f"{self.size[0]}x{self.size[1]}, fps {fps}, offset {self.offset})")

    # ---- for subclasses -----------------------------------------------------------------------
    @abstractmethod
    def _decode(self, index: int) -> np.ndarray:
        """Decode footage ``index`` (already range-checked) to (H, W, 3) uint8 RGB."""

    def _frame_name(self, index: int) -> str:
        """How errors name frame ``index`` (a sequence names the image file)."""
        return f"{self.path} frame {index}"
