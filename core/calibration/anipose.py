"""anipose / aniposelib ``calibration.toml`` and FreeMoCap's variant of it.

``[cam_N]`` tables (sorted naturally: cam_10 after cam_2), each with ``name`` and the OpenCV
layout of `camera_table`; rotation Rodrigues world->camera; usually millimetres (board square
size units). ``[metadata]`` (anipose: adjusted, error; FreeMoCap: charuco and path strings) skipped.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from .camera_table import camera_from_table
from .errors import fail
from .naming import check_unique, name_field, natural_key
from .rig import Parsed

CAM_KEY = re.compile(r"cam_\d+")


def cam_keys(doc: dict[str, Any]) -> list[str]:
    """``cam_N`` table keys in natural order."""
    return sorted((k for k, v in doc.items() if CAM_KEY.fullmatch(k) and isinstance(v, dict)), key=natural_key)


def read_anipose(path: Path, doc: dict[str, Any]) -> Parsed:
    """Cameras of a parsed anipose / FreeMoCap TOML document (file units)."""
    keys = cam_keys(doc)
    if not keys:
        raise fail(path, "no [cam_N] tables")
    warnings: list[str] = []
    cams = [camera_from_table(path, doc[k], name_field(path, doc[k], k), warnings, extra={"source_name": k})
            for k in keys]
    check_unique(path, [c.name for c in cams])
    return Parsed(cams, warnings)
