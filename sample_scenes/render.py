"""bpy: render the calibrated cameras (distortion applied by remapping an overscan render)."""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import bpy
import cv2
import numpy as np

from ..core.camera import Camera
from ..adapters.scene_cameras import apply_camera_resolution, create_camera_object
from .distortion import apply_distortion, distortion_maps, overscan_camera, supersampled

RENDER_COLLECTION = "drapecap_render_cameras"
SUPERSAMPLE = 2  # renders are box-filtered from 2x2 samples per pixel (physical anti-aliasing)


@dataclass
class RenderView:
    """One calibrated camera and the distortion-free, overscan, supersampled Blender camera that renders it.

    Attributes:
        camera: the calibrated camera (the footage's).
        render_object: the Blender camera (SUPERSAMPLE x the overscan size, no distortion).
        overscan_size: (w, h) of the box-filtered render before the distortion remap.
        maps: cv2.remap maps overscan -> footage, None without distortion.
    """

    camera: Camera
    render_object: bpy.types.Object
    overscan_size: tuple[int, int]
    maps: tuple[np.ndarray, np.ndarray] | None


def make_views(cameras: list[Camera], scene: bpy.types.Scene) -> list[RenderView]:
    """A render camera object per calibrated camera in the collection RENDER_COLLECTION."""
    coll = bpy.data.collections.get(RENDER_COLLECTION) or bpy.data.collections.new(RENDER_COLLECTION)
    if coll.name not in scene.collection.children:
        scene.collection.children.link(coll)
    views = []
    for cam in cameras:
        rcam, pad = overscan_camera(cam)
        scam = supersampled(rcam, SUPERSAMPLE)
        scam.name = f"{cam.name}_render"
        obj = create_camera_object(scam, coll)
        views.append(RenderView(camera=cam, render_object=obj, overscan_size=rcam.size,
                                maps=distortion_maps(cam, pad) if cam.has_distortion else None))
    bpy.context.view_layer.update()
    return views


def remove_views(views: list[RenderView]) -> None:
    for v in views:
        data = v.render_object.data
        bpy.data.objects.remove(v.render_object)
        bpy.data.cameras.remove(data)
    coll = bpy.data.collections.get(RENDER_COLLECTION)
    if coll is not None and not coll.objects:
        bpy.data.collections.remove(coll)


@contextlib.contextmanager
def quiet():
    """Silence Blender's own per-render log lines (C-level stdout/stderr) for the duration."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


class Renderer:
    """Renders views of the current frame to uint8 BGR arrays (through a scratch PNG)."""

    def __init__(self, scene: bpy.types.Scene) -> None:
        self.scene = scene
        self._dir = tempfile.TemporaryDirectory(prefix="drapecap-render-")
        self._png = str(Path(self._dir.name) / "view.png")

    def render(self, view: RenderView) -> np.ndarray:
        """(h, w, 3) uint8 BGR image of ``view.camera`` (distorted if it has distortion)."""
        scene = self.scene
        scene.camera = view.render_object
        apply_camera_resolution(scene, view.render_object)
        scene.render.filepath = self._png
        with quiet():
            bpy.ops.render.render(write_still=True)
        img = cv2.imread(self._png, cv2.IMREAD_COLOR)
        if img is None:
            raise RuntimeError(f"render of camera '{view.camera.name}' produced no image at {self._png}")
        img = cv2.resize(img, view.overscan_size, interpolation=cv2.INTER_AREA)
        return apply_distortion(img, view.maps)

    def close(self) -> None:
        self._dir.cleanup()
