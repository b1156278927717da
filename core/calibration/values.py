"""Checked conversion of parsed file values (lists, strings, numbers) to numpy arrays."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import cv2
import numpy as np

from .errors import fail

# 3x3 matrices further than this from a rotation are rejected; closer ones are re-orthonormalised.
ROTATION_TOLERANCE = 1e-3


def as_array(value: Any, shape: tuple[int, ...] | None, path: Path, camera: str | None,
             field: str) -> np.ndarray:
    """A numeric float64 array of exactly ``shape`` (``-1`` = any length, None = any shape).

    Raises CalibrationError naming ``path``, ``camera`` and ``field`` for a wrong shape, a
    non-numeric entry or a non-finite number.
    """
    _check_numeric(value, path, camera, field)
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:  # ragged nesting
        raise fail(path, f"not a regular numeric array ({exc})", camera, field) from None
    if shape is not None and (arr.ndim != len(shape) or any(s not in (-1, a) for s, a in zip(shape, arr.shape))):
        raise fail(path, f"expected {_shape_text(shape)}, got {_shape_text(arr.shape)}", camera, field)
    if not np.all(np.isfinite(arr)):
        raise fail(path, "contains non-finite values", camera, field)
    return arr


def as_float(value: Any, path: Path, camera: str | None, field: str) -> float:
    """One finite number (strings such as ``"1.5"`` from XML attributes are accepted)."""
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            raise fail(path, f"non-numeric entry {value!r}", camera, field) from None
    return float(as_array(value, (), path, camera, field))


def rotation_from(value: Any, path: Path, camera: str | None, field: str,
                  warnings: list[str]) -> np.ndarray:
    """(3, 3) rotation from a Rodrigues vector (3,) or a 3x3 matrix.

    A matrix within ``ROTATION_TOLERANCE`` of a rotation is projected onto the nearest one
    (SVD) with a warning appended to ``warnings``; anything else raises CalibrationError.
    """
    arr = as_array(value, None, path, camera, field)
    if arr.shape == (3,):
        return cv2.Rodrigues(arr.reshape(3, 1))[0]
    if arr.shape != (3, 3):
        raise fail(path, f"expected a Rodrigues vector of 3 values or a 3x3 matrix, got "
                   f"{_shape_text(arr.shape)}", camera, field)
    err = float(np.abs(arr @ arr.T - np.eye(3)).max())
    det = float(np.linalg.det(arr))
    if err > ROTATION_TOLERANCE or det < 0:
        raise fail(path, f"is not a rotation matrix (|R R^T - I| = {err:.3g}, det = {det:.3g})", camera, field)
    if err > 1e-9:
        u, _, vt = np.linalg.svd(arr)
        arr = u @ vt
        warnings.append(f"{Path(path).name}: camera '{camera}': {field}: re-orthonormalised "
                        f"(|R R^T - I| was {err:.2g})")
    return arr


def _check_numeric(value: Any, path: Path, camera: str | None, field: str) -> None:
    if isinstance(value, (list, tuple)):
        for v in value:
            _check_numeric(v, path, camera, field)
    elif isinstance(value, np.ndarray):
        if not np.issubdtype(value.dtype, np.number):
            raise fail(path, f"non-numeric entries of type {value.dtype}", camera, field)
    elif isinstance(value, bool) or not isinstance(value, (int, float, np.number)):
        raise fail(path, f"non-numeric entry {value!r}", camera, field)


def _shape_text(shape: tuple[int, ...]) -> str:
    if len(shape) == 0:
        return "a single number"
    if len(shape) == 1:
        return f"{shape[0]} values" if shape[0] >= 0 else "a list of values"
    return "x".join("N" if s < 0 else str(s) for s in shape)
