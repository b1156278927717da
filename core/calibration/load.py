"""`load_calibration`: read any supported calibration file into a `Rig` in metres, +Z up."""

from __future__ import annotations

from pathlib import Path
from typing import Callable

from .anipose import read_anipose
from .caliscope import read_caliscope
from .detect import FORMATS, detect_format
from .easymocap import read_easymocap
from .errors import fail
from .opencv_single import read_opencv
from .pose2sim import read_pose2sim
from .qualisys import read_qualisys
from .rig import Parsed, Rig
from .tomlfile import read_toml
from .units import UNIT_OPTIONS, choose_units, to_metres
from .up_axis import apply_up, up_rotation

READERS: dict[str, Callable[[Path], Parsed]] = {
    "pose2sim": lambda p: read_pose2sim(p, read_toml(p)),
    "anipose": lambda p: read_anipose(p, read_toml(p)),
    "freemocap": lambda p: read_anipose(p, read_toml(p)),
    "caliscope": lambda p: read_caliscope(p, read_toml(p)),
    "easymocap": read_easymocap,
    "qualisys": read_qualisys,
    "opencv": read_opencv,
}
assert set(READERS) == set(FORMATS)


def load_calibration(path: Path | str, fmt: str = "auto", units: str = "auto", up: str = "+Z") -> Rig:
    """Cameras of a calibration file, translations in metres, world rotated so ``up`` is +Z.

    Args:
        path: the calibration file (for EasyMocap either intri.yml or extri.yml).
        fmt: "auto" (detect from content) or one of `FORMATS`.
        units: "auto" (from the rig's scale; Qualisys is mm) or "m" | "cm" | "mm" for the file.
        up: which axis of the file's world is up: "+Z" | "-Z" | "+Y" | "-Y" | "+X" | "-X".

    Raises:
        CalibrationError: naming the file and the field or camera.
    """
    path = Path(path)
    if fmt != "auto" and fmt not in READERS:
        raise fail(path, f"unknown format {fmt!r}; expected 'auto' or one of {', '.join(FORMATS)}", field="fmt")
    if units not in UNIT_OPTIONS:
        raise fail(path, f"unknown units {units!r}; expected one of {', '.join(UNIT_OPTIONS)}", field="units")
    up_rotation(up, path)
    if not path.is_file():
        raise fail(path, f"file not found ({path.resolve()})")
    fmt = detect_format(path) if fmt == "auto" else fmt
    parsed = READERS[fmt](path)
    unit, reason = choose_units(path, parsed, units)
    cameras = apply_up(to_metres(parsed.cameras, unit), up, path)
    return Rig(cameras=cameras, source=path, format=fmt, units=unit, units_reason=reason, up=up,
               warnings=list(parsed.warnings))
