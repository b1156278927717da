"""A video file read with cv2.VideoCapture, forward-reading sequential frames and seeking only on jumps."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from .footage_errors import FootageError
from .rgb8 import to_rgb8
from .footage_source import FootageSource, check_fps, check_int

VIDEO_EXTENSIONS = (".mp4", ".avi", ".mov", ".mkv", ".m4v", ".mpg", ".mpeg", ".wmv", ".webm",
                    ".mts", ".m2ts", ".mxf", ".flv", ".ogv", ".3gp")


def _open_capture(path: Path) -> cv2.VideoCapture:
    """An opened capture (FFmpeg backend first, then any); FootageError naming the file otherwise."""
    if not path.exists():
        raise FootageError(f"{path}: video file does not exist")
    if not path.is_file():
        raise FootageError(f"{path}: not a video file")
    for backend in (cv2.CAP_FFMPEG, cv2.CAP_ANY):
        capture = cv2.VideoCapture(str(path), backend)
        if capture.isOpened():
            return capture
        capture.release()
    raise FootageError(f"{path}: cannot open the video (not a video, corrupt, or a codec this "
                       f"OpenCV build cannot decode)")


def count_frames(path: Path) -> int:
    """Number of frames of a video by grabbing all of them (for containers that do not store it)."""
    capture = _open_capture(path)
    count = 0
    try:
        while capture.grab():
            count += 1
    finally:
        capture.release()
    if count == 0:
        raise FootageError(f"{path}: the video contains no decodable frames")
    return count


class VideoSource(FootageSource):
    """One video file.

    ``frame_count`` and ``fps`` come from the container (``fps`` argument overrides the container
    fps; a container without a frame count is counted by grabbing once). The capture stays open:
    reading index i then i + 1 reads forward; small forward jumps (<= ``max_forward_grab``) grab
    forward; backward or larger jumps seek with CAP_PROP_POS_FRAMES (counted in ``seeks``).
    Frame 0 is decoded when opening, to check the file decodes and to learn the size.
    """

    def __init__(self, path: str | Path, offset: int = 0, fps: float | None = None,
                 cache_size: int = 8, max_forward_grab: int = 30) -> None:
        path = Path(path)
        self._capture: cv2.VideoCapture | None = _open_capture(path)
        self._position: int | None = 0
        self.seeks = 0
        try:
            self._probe(path, offset, fps, cache_size, max_forward_grab)
        except BaseException:
            self._release()
            raise

    def _probe(self, path: Path, offset: int, fps: float | None, cache_size: int,
               max_forward_grab: int) -> None:
        """Read count, fps and frame 0 (cached) from the freshly opened capture."""
        assert self._capture is not None
        self.max_forward_grab = check_int(max_forward_grab, "max_forward_grab", path)
        if self.max_forward_grab < 0:
            raise FootageError(f"{path}: max_forward_grab must be >= 0, got {max_forward_grab}")
        container_fps = self._capture.get(cv2.CAP_PROP_FPS)
        if fps is None and container_fps > 0:
            fps = float(container_fps)
        count = int(round(self._capture.get(cv2.CAP_PROP_FRAME_COUNT)))
        if count <= 0:
            count = count_frames(path)
        ok, bgr = self._capture.read()
        if not ok or bgr is None:
            raise FootageError(f"{path}: the video opens but its first frame cannot be decoded")
        self._position = 1
        first = to_rgb8(bgr, path, 0)
        super().__init__(path, count, check_fps(fps, path), (first.shape[1], first.shape[0]),
                         offset, cache_size)
        first.setflags(write=False)
        self.cache.put(0, first)

    def _decode(self, index: int) -> np.ndarray:
        if self._capture is None:
            self._capture = _open_capture(self.path)
            self._position = 0
        capture = self._capture
        if self._position is None or not (self._position <= index <= self._position + self.max_forward_grab):
            capture.set(cv2.CAP_PROP_POS_FRAMES, index)
            self.seeks += 1
            self._position = index
        while self._position < index:
            if not capture.grab():
                self._position = None
                raise FootageError(f"{self.path}: cannot decode frame {self._position_text(index)}")
            self._position += 1
        ok, bgr = capture.read()
        if not ok or bgr is None:
            self._position = None
            raise FootageError(f"{self.path}: cannot decode frame {self._position_text(index)}")
        self._position = index + 1
        return to_rgb8(bgr, self.path, index)

    def _position_text(self, index: int) -> str:
        return f"{index} (the container reports {self.frame_count} frames)"

    def _release(self) -> None:
        if self._capture is not None:
            self._capture.release()
        self._capture = None
        self._position = None

    def close(self) -> None:
        """Release the capture and the cache; a later read reopens the file."""
        self._release()
        super().close()
