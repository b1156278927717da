"""Overlay files: ``<out>/<camera>/<frame:06d>.png`` per frame and ``<out>/<camera>.mp4`` per camera;
optionally the model's mask ``<out>/masks/<camera>/<frame:06d>.png`` (0 / 255, for compositing and checks).

Every file is written under a temporary name in its final folder and renamed into place (``os.replace``),
so a killed run never leaves a truncated file under a final name. A camera's video is encoded while the
frames arrive (mp4v in an .mp4; if this OpenCV build cannot encode mp4v, MJPG in an .avi) and renamed
only by ``finish()``: a cancelled or failed run keeps its PNGs but leaves no video.
"""

from __future__ import annotations

import os
from pathlib import Path

import cv2
import numpy as np

from ..take.atomic import write_bytes_atomic

PNG_PATTERN = "{frame:06d}.png"
MASK_FOLDER = "masks"
VIDEO_CODECS = (("mp4v", ".mp4"), ("MJPG", ".avi"))


def write_png_atomic(path: Path, image_rgb: np.ndarray, compression: int = 3) -> None:
    """(H, W, 3) uint8 RGB image to a PNG at ``path`` (atomic); OSError naming the file on failure."""
    ok, buf = cv2.imencode(".png", cv2.cvtColor(np.ascontiguousarray(image_rgb), cv2.COLOR_RGB2BGR),
                           [cv2.IMWRITE_PNG_COMPRESSION, int(compression)])
    if not ok:
        raise OSError(f"{path}: could not encode the PNG")
    write_bytes_atomic(path, buf.tobytes())


def open_video(path_stem: Path, fps: float, size: tuple[int, int]) -> tuple[cv2.VideoWriter, Path, Path]:
    """(writer, temporary path, final path) of the first codec in VIDEO_CODECS this OpenCV can encode.

    ``path_stem`` is the final path without extension; OSError when no codec opens.
    """
    for fourcc, ext in VIDEO_CODECS:
        final = path_stem.with_name(path_stem.name + ext)
        tmp = path_stem.with_name(f".{path_stem.name}.partial{ext}")  # OpenCV picks the container by extension
        writer = cv2.VideoWriter(str(tmp), cv2.VideoWriter_fourcc(*fourcc), float(fps), tuple(size))
        if writer.isOpened():
            return writer, tmp, final
        writer.release()
        if tmp.exists():
            tmp.unlink()
    raise OSError(f"{path_stem}: no video encoder available (tried {', '.join(c for c, _ in VIDEO_CODECS)})")


class OverlayWriter:
    """Writes the overlay frames of several cameras.

    Args:
        out_dir: the output folder (created).
        fps: video frame rate.
        video: also encode one video per camera.
        png: write the PNG frames.
        masks: also write the model masks.
    """

    def __init__(self, out_dir: Path | str, fps: float, video: bool = True, png: bool = True,
                 masks: bool = False) -> None:
        if not fps or fps <= 0:
            raise ValueError(f"{out_dir}: fps must be positive, got {fps!r}")
        self.out_dir = Path(out_dir)
        self.fps = float(fps)
        self.video, self.png, self.masks = bool(video), bool(png), bool(masks)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self._videos: dict[str, tuple[cv2.VideoWriter, Path, Path, tuple[int, int]]] = {}
        self.videos: dict[str, Path] = {}

    def png_path(self, camera: str, frame: int) -> Path:
        return self.out_dir / camera / PNG_PATTERN.format(frame=int(frame))

    def mask_path(self, camera: str, frame: int) -> Path:
        return self.out_dir / MASK_FOLDER / camera / PNG_PATTERN.format(frame=int(frame))

    def write_mask(self, camera: str, frame: int, mask: np.ndarray) -> None:
        """(H, W) bool model mask of ``camera`` at ``frame`` as a 0 / 255 PNG (when ``masks`` is on)."""
        if not self.masks:
            return
        path = self.mask_path(camera, frame)
        path.parent.mkdir(parents=True, exist_ok=True)
        ok, buf = cv2.imencode(".png", np.asarray(mask, bool).astype(np.uint8) * 255)
        if not ok:
            raise OSError(f"{path}: could not encode the PNG")
        write_bytes_atomic(path, buf.tobytes())

    def write(self, camera: str, frame: int, image_rgb: np.ndarray) -> None:
        """Add (H, W, 3) uint8 RGB ``image_rgb`` as ``frame`` of ``camera`` (frames in order per camera)."""
        if self.png:
            path = self.png_path(camera, frame)
            path.parent.mkdir(parents=True, exist_ok=True)
            write_png_atomic(path, image_rgb)
        if self.video:
            size = (image_rgb.shape[1], image_rgb.shape[0])
            if camera not in self._videos:
                self._videos[camera] = (*open_video(self.out_dir / camera, self.fps, size), size)
            writer, tmp, _, vsize = self._videos[camera]
            if size != vsize:
                raise ValueError(f"camera '{camera}': frame {frame} is {size[0]}x{size[1]}, its video is "
                                 f"{vsize[0]}x{vsize[1]}")
            writer.write(cv2.cvtColor(np.ascontiguousarray(image_rgb), cv2.COLOR_RGB2BGR))

    def finish(self) -> dict[str, Path]:
        """Close every video and rename it into place; returns camera -> video path."""
        for camera, (writer, tmp, final, _) in list(self._videos.items()):
            writer.release()
            os.replace(tmp, final)
            self.videos[camera] = final
            del self._videos[camera]
        return dict(self.videos)

    def abort(self) -> None:
        """Close and delete the unfinished videos (the PNGs written so far stay)."""
        for writer, tmp, _, _ in self._videos.values():
            writer.release()
            if tmp.exists():
                tmp.unlink()
        self._videos.clear()
