"""The calibration importers' error type and its message format."""

from __future__ import annotations

from pathlib import Path


class CalibrationError(ValueError):
    """A calibration file could not be read; the message names the file and the field or camera.

    Example message: ``calib.toml: camera 'cam02': matrix: expected 3x3, got 2x3``.
    """


def where(path: Path | str, camera: str | None = None, field: str | None = None) -> str:
    """Message prefix ``"<file name>: camera '<camera>': <field>"`` (parts omitted when None)."""
    parts = [Path(path).name]
    if camera is not None:
        parts.append(f"camera '{camera}'")
    if field is not None:
        parts.append(field)
    return ": ".join(parts)


def fail(path: Path | str, why: str, camera: str | None = None, field: str | None = None) -> CalibrationError:
    """A CalibrationError ``"<where>: <why>"`` to raise."""
    return CalibrationError(f"{where(path, camera, field)}: {why}")
