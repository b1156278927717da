"""One camera from a TOML table in the OpenCV layout shared by Pose2Sim, anipose, FreeMoCap and Caliscope.

Keys: ``size`` [w, h] pixels, ``matrix`` 3x3 K, ``distortions`` k1 k2 p1 p2 [k3 ...],
``rotation`` world->camera (Rodrigues (3,) or 3x3), ``translation`` (3,) world->camera,
optional ``fisheye`` (bool).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..camera import Camera
from .errors import fail
from .rig import IDENTITY_POSE, make_camera
from .values import as_array, rotation_from

REQUIRED_INTRINSICS = ("size", "matrix", "distortions")


def camera_from_table(path: Path, table: Any, name: str, warnings: list[str],
                      extra: dict | None = None, allow_missing_pose: bool = False) -> Camera:
    """Camera ``name`` from ``table``; lengths in file units.

    With ``allow_missing_pose`` a table without rotation and translation gives a camera at the
    origin with identity rotation (and a warning); otherwise both are required.
    """
    if not isinstance(table, dict):
        raise fail(path, f"expected a table, got {type(table).__name__}", camera=name)
    for key in REQUIRED_INTRINSICS:
        if key not in table:
            raise fail(path, "missing", camera=name, field=key)
    size = as_array(table["size"], (2,), path, name, "size")
    K = as_array(table["matrix"], (3, 3), path, name, "matrix")
    dist = as_array(table["distortions"], (-1,), path, name, "distortions")
    fisheye = table.get("fisheye", False)
    if not isinstance(fisheye, bool):
        raise fail(path, f"expected true or false, got {fisheye!r}", camera=name, field="fisheye")
    has_r, has_t = "rotation" in table, "translation" in table
    if has_r and has_t:
        R = rotation_from(table["rotation"], path, name, "rotation", warnings)
        t = as_array(table["translation"], (3,), path, name, "translation")
    elif allow_missing_pose and not has_r and not has_t:
        R, t = IDENTITY_POSE
        warnings.append(f"{path.name}: camera '{name}': no extrinsics; placed at the origin with identity rotation")
    else:
        raise fail(path, "missing", camera=name, field="translation" if has_r else "rotation")
    if np.any(size != np.round(size)):
        raise fail(path, f"expected whole pixels, got {size.tolist()}", camera=name, field="size")
    return make_camera(path, name, K, dist, R, t, (size[0], size[1]), fisheye, extra)
