"""World up axis: rotate a calibration's world so that its up axis becomes +Z (Blender's up).

A world point ``X`` becomes ``A @ X`` with the proper rotation ``A = UP_ROTATIONS[up]``
(det +1, ``A @ up_vector = +Z``); each camera becomes ``R' = R A^T``, ``t' = t`` so that it sees
``A @ X`` exactly where it saw ``X``. The rotations (``(x, y, z)`` -> new coordinates):

- ``+Z``: identity, ``(x, y, z)``
- ``-Z``: 180 degrees about X, ``(x, -y, -z)``
- ``+Y``: +90 degrees about X, ``(x, -z, y)`` (the usual Y-up -> Z-up conversion)
- ``-Y``: -90 degrees about X, ``(x, z, -y)``
- ``+X``: -90 degrees about Y, ``(-z, y, x)``
- ``-X``: +90 degrees about Y, ``(z, y, -x)``
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..camera import Camera
from .errors import fail

UP_ROTATIONS: dict[str, np.ndarray] = {
    "+Z": np.eye(3),
    "-Z": np.array([[1.0, 0, 0], [0, -1, 0], [0, 0, -1]]),
    "+Y": np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]]),
    "-Y": np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]]),
    "+X": np.array([[0.0, 0, -1], [0, 1, 0], [1, 0, 0]]),
    "-X": np.array([[0.0, 0, 1], [0, 1, 0], [-1, 0, 0]]),
}


def up_rotation(up: str, path: Path | str = "calibration") -> np.ndarray:
    """(3, 3) rotation ``A`` taking the ``up`` axis of the file's world to +Z."""
    if up not in UP_ROTATIONS:
        raise fail(path, f"unknown up axis {up!r}; expected one of {', '.join(UP_ROTATIONS)}", field="up")
    return UP_ROTATIONS[up].copy()


def apply_up(cameras: list[Camera], up: str, path: Path | str = "calibration") -> list[Camera]:
    """Cameras in the world rotated by ``up_rotation(up)``: ``R' = R A^T``, ``t`` unchanged."""
    A = up_rotation(up, path)
    return [c.with_pose(c.R @ A.T, c.t) for c in cameras]
