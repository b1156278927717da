"""Length units of a calibration file: detection from the rig's scale, override, conversion to metres.

Scale = median distance of the camera centres from their centroid (in file units); with fewer
than two distinct centres, the median ``|t|`` (distance of the world origin from the cameras);
with all translations zero (intrinsics only) there is no scale and metres are assumed.
A studio rig is 1-20 m across, so its scale is about 0.5-10 m: 50-1000 in cm, 500-10000 in mm.
Thresholds sit between: scale < ``CM_ABOVE`` is metres, < ``MM_ABOVE`` centimetres, else millimetres.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..camera import Camera
from .errors import fail
from .rig import Parsed

TO_METRES = {"m": 1.0, "cm": 0.01, "mm": 0.001}
UNIT_WORDS = {"m": "metres", "cm": "centimetres", "mm": "millimetres"}
UNIT_OPTIONS = ("auto", *TO_METRES)
CM_ABOVE = 30.0
MM_ABOVE = 400.0
DISTINCT = 1e-9


def rig_scale(cameras: list[Camera]) -> tuple[float, str] | None:
    """(scale in file units, what it measures), or None when every translation is zero."""
    centres = np.array([c.center for c in cameras])
    if len(cameras) >= 2:
        spread = np.linalg.norm(centres - centres.mean(axis=0), axis=1)
        if np.max(spread) > DISTINCT:
            return float(np.median(spread)), "median camera distance from the rig centroid"
    t = np.array([np.linalg.norm(c.t) for c in cameras])
    if np.max(t) > DISTINCT:
        return float(np.median(t)), "median camera distance from the world origin"
    return None


def unit_from_scale(scale: float) -> str:
    """"m" | "cm" | "mm" for a rig of ``scale`` file units (see module docstring)."""
    return "m" if scale < CM_ABOVE else "cm" if scale < MM_ABOVE else "mm"


def choose_units(path: Path, parsed: Parsed, requested: str) -> tuple[str, str]:
    """(unit, reason) for ``requested`` in ``UNIT_OPTIONS``."""
    if requested not in UNIT_OPTIONS:
        raise fail(path, f"unknown units {requested!r}; expected one of {', '.join(UNIT_OPTIONS)}", field="units")
    if requested != "auto":
        if parsed.units is not None and parsed.units != requested:
            return requested, f"explicit units={requested!r} (overriding: {parsed.units_reason})"
        return requested, f"explicit units={requested!r}"
    if parsed.units is not None:
        return parsed.units, f"auto: {parsed.units_reason}"
    found = rig_scale(parsed.cameras)
    if found is None:
        return "m", "auto: no extrinsics (every translation is zero), metres assumed"
    scale, what = found
    unit = unit_from_scale(scale)
    return unit, f"auto: {what} {scale:.4g} (file units) looks like {UNIT_WORDS[unit]}"


def to_metres(cameras: list[Camera], unit: str) -> list[Camera]:
    """Cameras with ``t`` converted from ``unit`` to metres (R, K unchanged)."""
    f = TO_METRES[unit]
    return [c.with_pose(c.R, c.t * f) for c in cameras]
