"""The footage of a scene's DrapeCap cameras, read frame by frame for tracking and overlays.

Each camera object names its footage (``custom_properties.FOOTAGE``, a path that may be "//" relative to
the saved .blend, resolved with ``bpy.path.abspath``) and its frame offset. Frames are RGB images at the
calibrated size (``core.footage.fit``). Each source keeps the last decoded frames in a cache whose size is
the extension's *Footage Cache* preference.
"""

from __future__ import annotations

from pathlib import Path

import bpy
import numpy as np

from ..addon.preferences import footage_cache_frames
from ..core.camera import Camera
from ..core.footage import FootageError, FootageSource, open_source
from ..core.footage.fit import fit_to_calibration
from . import custom_properties as props
from .jobs import UserError


def footage_path(obj: bpy.types.Object) -> str:
    """The absolute path of a camera object's footage ("//" paths are relative to the .blend's folder)."""
    return bpy.path.abspath(obj[props.FOOTAGE])


class SceneFootage:
    """The footage of ``cam_objects`` (the cameras ``cameras`` of the same order) over take frames ``frames``.

    Raises UserError (every source closed again) for footage that cannot be opened or does not cover
    ``frames[0]..frames[-1]``, naming the camera.
    """

    def __init__(self, cam_objects: list[bpy.types.Object], cameras: list[Camera], frames: list[int]) -> None:
        self.cameras = cameras
        self.sources: list[FootageSource] = []
        cache_size = footage_cache_frames()
        try:
            for obj in cam_objects:
                src = open_source(footage_path(obj), offset=int(obj.get(props.FOOTAGE_OFFSET, 0)),
                                  cache_size=cache_size)
                self.sources.append(src)
                first, last = src.take_frame_range
                if frames[0] < first or frames[-1] > last:
                    raise UserError(f"camera '{obj.name}': footage {Path(src.path).name} covers frames {first}-{last}, "
                                    f"shorter than the frame range {frames[0]}-{frames[-1]}")
        except FootageError as exc:
            self.close()
            raise UserError(str(exc)) from None
        except UserError:
            self.close()
            raise

    def read(self, frame: int) -> list[np.ndarray]:
        """One (H, W, 3) uint8 RGB image per camera at take frame ``frame``, at its calibrated size."""
        return [fit_to_calibration(np.asarray(src.read_take_frame(frame)), cam.size)
                for cam, src in zip(self.cameras, self.sources)]

    def close(self) -> None:
        for src in self.sources:
            src.close()
