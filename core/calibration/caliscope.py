"""Caliscope ``camera_array.toml`` (and the ``[cam_N]`` tables of its ``config.toml``).

``[cameras.N]`` (or ``[cam_N]``) tables (natural order) in the OpenCV layout of `camera_table`, rotation
world->camera as Rodrigues (3,) or a 3x3 matrix; metres. ``ignore = true`` cameras are skipped
(with a warning); cameras without extrinsics sit at the origin (with a warning).
Cameras are named ``cam_N`` like Caliscope's videos (``cam_N.mp4``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .anipose import cam_keys
from .camera_table import camera_from_table
from .errors import fail
from .naming import natural_key
from .rig import Parsed


def read_caliscope(path: Path, doc: dict[str, Any]) -> Parsed:
    """Cameras of a parsed Caliscope TOML document (file units)."""
    tables = doc.get("cameras")
    prefix = "cam_"
    if not isinstance(tables, dict) or not tables:
        tables, prefix = {k: doc[k] for k in cam_keys(doc)}, ""
    if not tables:
        raise fail(path, "no [cameras.N] or [cam_N] tables")
    warnings: list[str] = []
    cams = []
    for key in sorted(tables, key=natural_key):
        name = f"{prefix}{key}"
        table = tables[key]
        ignore = table.get("ignore", False) if isinstance(table, dict) else False
        if not isinstance(ignore, bool):
            raise fail(path, f"expected true or false, got {ignore!r}", camera=name, field="ignore")
        if ignore:
            warnings.append(f"{path.name}: camera '{name}': skipped (ignore = true)")
            continue
        extra: dict[str, Any] = {"source_name": key}
        if isinstance(table.get("error"), (int, float)):
            extra["error"] = float(table["error"])
        cams.append(camera_from_table(path, table, name, warnings, extra=extra, allow_missing_pose=True))
    if not cams:
        raise fail(path, "every camera has ignore = true")
    return Parsed(cams, warnings)
