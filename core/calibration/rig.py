"""The imported rig (`Rig`) and what a format reader hands to the loader (`Parsed`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..camera import Camera, CameraModelError
from .errors import fail


@dataclass
class Rig:
    """Cameras of one calibration file, in metres with the requested up axis applied.

    Attributes:
        cameras: in the file's order (natural order for cam_N / numbered tables).
        source: the file read.
        format: "pose2sim" | "anipose" | "freemocap" | "caliscope" | "easymocap" | "qualisys" | "opencv".
        units: unit of lengths in the file: "m" | "mm" | "cm".
        units_reason: how ``units`` was chosen.
        up: the up option applied ("+Z", "-Y", ...).
        warnings: anything the user should know (missing extrinsics, skipped cameras, ...).
    """

    cameras: list[Camera]
    source: Path
    format: str
    units: str
    units_reason: str
    up: str
    warnings: list[str] = field(default_factory=list)

    def camera(self, name: str) -> Camera:
        """The camera called ``name``; KeyError listing the available names otherwise."""
        for cam in self.cameras:
            if cam.name == name:
                return cam
        raise KeyError(f"{self.source.name}: no camera {name!r}; available: "
                       f"{', '.join(repr(c.name) for c in self.cameras)}")

    @property
    def names(self) -> list[str]:
        """Camera names in order."""
        return [c.name for c in self.cameras]


@dataclass
class Parsed:
    """A format reader's result, lengths still in file units and world axes as in the file.

    Attributes:
        cameras: the cameras (t in file units).
        warnings: messages for `Rig.warnings`.
        units: the unit fixed by the format's definition (e.g. Qualisys mm), or None to detect.
        units_reason: why ``units`` is fixed.
    """

    cameras: list[Camera]
    warnings: list[str] = field(default_factory=list)
    units: str | None = None
    units_reason: str = ""


def make_camera(path: Path, name: str, K: np.ndarray, dist: np.ndarray, R: np.ndarray, t: np.ndarray,
                size: tuple[float, float], fisheye: bool = False, extra: dict | None = None) -> Camera:
    """`Camera` whose CameraModelError is re-raised as a CalibrationError naming ``path``."""
    try:
        return Camera(name=name, K=K, dist=dist, R=R, t=t, size=(size[0], size[1]), fisheye=fisheye,
                      extra=dict(extra or {}))
    except CameraModelError as exc:
        raise fail(path, str(exc).removeprefix(f"camera '{name}': "), camera=name) from None


IDENTITY_POSE = (np.eye(3), np.zeros(3))
