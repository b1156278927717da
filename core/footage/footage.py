"""All cameras' footage of one take: camera name -> FootageSource, with consistency checks."""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path

import numpy as np

from ..camera import Camera
from .footage_errors import FootageError, FootageWarning
from .open_source import open_source
from .footage_source import FootageSource

FPS_TOLERANCE = 1e-4  # relative: 29.97 vs 30 differ, 29.97003 vs 29.97 agree


def rates_agree(rates: Iterable[float]) -> bool:
    """Whether frame rates (fps) agree within FPS_TOLERANCE relative to the largest."""
    rates = list(rates)
    return not rates or max(rates) - min(rates) <= FPS_TOLERANCE * max(rates)


class Footage:
    """Camera name -> FootageSource for one take.

    ``read(camera, frame)`` takes the 1-based take frame (each source applies its offset).
    ``frame_count`` is the minimum footage length over cameras; ``take_frame_range`` the take
    frames every camera can read given the offsets. Inconsistencies (fps mismatch, footage size
    differing from the calibration's size) warn with FootageWarning and are kept in ``warnings``.
    """

    def __init__(self, sources: Mapping[str, FootageSource],
                 cameras: Mapping[str, Camera] | Iterable[Camera] | None = None) -> None:
        if not sources:
            raise FootageError("no footage: the camera -> footage mapping is empty")
        self.sources: dict[str, FootageSource] = dict(sources)
        if cameras is None:
            self.cameras: dict[str, Camera] = {}
        elif isinstance(cameras, Mapping):
            self.cameras = dict(cameras)
        else:
            self.cameras = {c.name: c for c in cameras}
        self.warnings: list[str] = []
        self._check()

    @classmethod
    def open(cls, paths: Mapping[str, str | Path], offsets: Mapping[str, int] | None = None,
             fps: float | None = None, cameras: Mapping[str, Camera] | Iterable[Camera] | None = None,
             cache_size: int = 8) -> "Footage":
        """Open every camera's footage (``paths`` e.g. ``match_footage(...).require_all()``);
        ``offsets`` per camera (default 0), ``fps`` for all (see :func:`open_source`)."""
        offsets = dict(offsets or {})
        unknown = sorted(set(offsets) - set(paths))
        if unknown:
            raise FootageError(f"offsets given for camera(s) without footage: {', '.join(unknown)}")
        opened: dict[str, FootageSource] = {}
        try:
            for name, path in paths.items():
                opened[name] = open_source(path, offset=offsets.get(name, 0), fps=fps, cache_size=cache_size)
        except FootageError as exc:
            for source in opened.values():
                source.close()
            raise FootageError(f"camera {name}: {exc}") from exc
        return cls(opened, cameras)

    def _warn(self, message: str) -> None:
        self.warnings.append(message)
        warnings.warn(message, FootageWarning, stacklevel=3)

    def _check(self) -> None:
        rates = {name: s.fps for name, s in self.sources.items() if s.fps is not None}
        if not rates_agree(rates.values()):
            listing = ", ".join(f"{n} {f:g}" for n, f in rates.items())
            self._warn(f"footage frame rates differ: {listing} fps")
        for name, source in self.sources.items():
            camera = self.cameras.get(name)
            if camera is None or tuple(camera.size) == source.size:
                continue
            footage, calib = source.size, tuple(camera.size)
            rotated = " (rotated by 90 degrees?)" if footage == calib[::-1] else ""
            self._warn(f"camera {name}: footage {source.path} is {footage[0]}x{footage[1]} but the "
                       f"calibration says {calib[0]}x{calib[1]}{rotated}")

    # ---- access -------------------------------------------------------------------------------
    def source(self, camera: str) -> FootageSource:
        """The source of ``camera``; FootageError naming it and the known cameras."""
        try:
            return self.sources[camera]
        except KeyError:
            raise FootageError(f"no footage for camera {camera!r} (footage cameras: "
                               f"{', '.join(self.sources)})") from None

    def read(self, camera: str, frame: int) -> np.ndarray:
        """(H, W, 3) uint8 RGB image of ``camera`` at 1-based take ``frame``."""
        return self.source(camera).read_take_frame(frame)

    @property
    def camera_names(self) -> list[str]:
        """Cameras with footage, in mapping order."""
        return list(self.sources)

    @property
    def frame_count(self) -> int:
        """Minimum number of footage frames over cameras (offsets not applied)."""
        return min(s.frame_count for s in self.sources.values())

    @property
    def take_frame_range(self) -> tuple[int, int]:
        """(first, last) inclusive take frames all cameras can read (last < first: none)."""
        ranges = [s.take_frame_range for s in self.sources.values()]
        return max(r[0] for r in ranges), min(r[1] for r in ranges)

    @property
    def fps(self) -> float | None:
        """The common frame rate, or None when unknown for all or inconsistent."""
        rates = [s.fps for s in self.sources.values() if s.fps is not None]
        if not rates or not rates_agree(rates):
            return None
        return rates[0]

    def __getitem__(self, camera: str) -> FootageSource:
        return self.source(camera)

    def __contains__(self, camera: object) -> bool:
        return camera in self.sources

    def __iter__(self) -> Iterator[str]:
        return iter(self.sources)

    def __len__(self) -> int:
        return len(self.sources)

    def close(self) -> None:
        """Close every source."""
        for source in self.sources.values():
            source.close()

    def __enter__(self) -> "Footage":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
