"""Overlay every frame of a take for every camera, writing the files as the frames are drawn.

``overlay_frames`` is a generator (one ``OverlayFrame`` per frame, for progress and cancelling; the
Blender operator steps it). ``render_overlays`` runs the fast OpenCV path to the end without Blender,
for the command line and batch runs.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterator, Sequence

import numpy as np

from ..camera import Camera
from .draw import ViewOverlay, draw_overlay
from .overlay_mesh import OverlayMesh
from .writer import OverlayWriter

# (frame, camera index, camera, (h, w, 3) uint8 RGB footage) -> the view's overlay
ViewDrawer = Callable[[int, int, Camera, np.ndarray], ViewOverlay]


@dataclass
class OverlayFrame:
    """One frame's overlays.

    Attributes:
        frame: the frame number.
        masks: camera name -> (h, w) bool model mask.
        seconds: camera name -> seconds to draw that view (without reading and writing files).
        total_seconds: the whole frame, reading and writing included.
    """

    frame: int
    masks: dict[str, np.ndarray]
    seconds: dict[str, float]
    total_seconds: float


@dataclass
class OverlaySummary:
    """What ``render_overlays`` wrote.

    Attributes:
        out_dir: the output folder; PNGs in ``out_dir/<camera>/<frame:06d>.png``.
        frames: frames written.
        videos: camera -> video file.
        seconds_per_view: mean drawing time per camera and frame.
    """

    out_dir: Path
    frames: list[int] = field(default_factory=list)
    videos: dict[str, Path] = field(default_factory=dict)
    seconds_per_view: float = 0.0


def fast_drawer(meshes_at: Callable[[int], Sequence[OverlayMesh]], outline: bool = True,
                max_edge_px: float = 16.0) -> ViewDrawer:
    """A ViewDrawer for the OpenCV path; ``meshes_at(frame)`` is called once per frame (cached for its views)."""
    cache: dict[int, list[OverlayMesh]] = {}

    def draw(frame: int, _index: int, camera: Camera, image: np.ndarray) -> ViewOverlay:
        if frame not in cache:
            cache.clear()
            cache[frame] = list(meshes_at(frame))
        return draw_overlay(image, camera, cache[frame], outline=outline, max_edge_px=max_edge_px)

    return draw


def _footage(images: Sequence[np.ndarray | None], cameras: Sequence[Camera], frame: int) -> list[np.ndarray]:
    if len(images) != len(cameras):
        raise ValueError(f"frame {frame}: {len(images)} footage images for {len(cameras)} cameras")
    out = []
    for img, cam in zip(images, cameras):
        w, h = cam.size
        out.append(np.zeros((h, w, 3), np.uint8) if img is None else np.asarray(img))
    return out


def overlay_frames(cameras: Sequence[Camera], read_images: Callable[[int], Sequence[np.ndarray | None]],
                   frames: Sequence[int], draw: ViewDrawer, writer: OverlayWriter) -> Iterator[OverlayFrame]:
    """Draw and write every frame of every camera; yields one OverlayFrame per frame.

    Args:
        cameras: the calibrated cameras (names are the output folder names).
        read_images: frame -> one (h, w, 3) uint8 RGB footage image (or None: black) per camera.
        frames: frame numbers, in order.
        draw: the view drawer (``fast_drawer`` or a renderer's).
        writer: where the images go; its videos are renamed into place after the last frame (then in
            ``writer.videos``), closing the generator early deletes them (the PNGs stay).
    """
    names = [c.name for c in cameras]
    if len(set(names)) != len(names):
        raise ValueError(f"camera names must be unique, got {names}")
    finished = False
    try:
        for frame in frames:
            t0 = time.perf_counter()
            images = _footage(read_images(frame), cameras, frame)
            masks, seconds = {}, {}
            for i, (cam, img) in enumerate(zip(cameras, images)):
                t = time.perf_counter()
                view = draw(frame, i, cam, img)
                seconds[cam.name] = time.perf_counter() - t
                writer.write(cam.name, frame, view.image)
                writer.write_mask(cam.name, frame, view.mask)
                masks[cam.name] = view.mask
            yield OverlayFrame(frame=int(frame), masks=masks, seconds=seconds, total_seconds=time.perf_counter() - t0)
        writer.finish()
        finished = True
    finally:
        if not finished:
            writer.abort()


def render_overlays(cameras: Sequence[Camera], read_images: Callable[[int], Sequence[np.ndarray | None]],
                    frames: Sequence[int], meshes_at: Callable[[int], Sequence[OverlayMesh]], out_dir: Path | str,
                    fps: float, video: bool = True, png: bool = True, masks: bool = False, outline: bool = True,
                    progress: Callable[[str], None] = lambda _msg: None) -> OverlaySummary:
    """The fast OpenCV overlays of ``frames`` for every camera, written to ``out_dir``.

    ``meshes_at(frame)`` gives the posed meshes (body, skirt, ...) of a frame in world metres.
    """
    summary = OverlaySummary(out_dir=Path(out_dir))
    total, views = 0.0, 0
    frames = list(frames)
    writer = OverlayWriter(out_dir, fps, video=video, png=png, masks=masks)
    for k, result in enumerate(overlay_frames(cameras, read_images, frames, fast_drawer(meshes_at, outline), writer)):
        summary.frames.append(result.frame)
        total += sum(result.seconds.values())
        views += len(result.seconds)
        progress(f"overlay frame {result.frame} ({k + 1}/{len(frames)}): {result.total_seconds:.2f} s")
    summary.seconds_per_view = total / max(1, views)
    summary.videos = dict(writer.videos)
    return summary
