"""Pose2Sim ``Calib.toml``.

One table per camera (top-level ``[cam]`` or nested ``[cameras.cam]``), ``[metadata]`` skipped;
the OpenCV layout of `camera_table`; rotation is Rodrigues world->camera; metres.
Cameras keep the file order and take their ``name`` (else the table key).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .camera_table import camera_from_table
from .errors import fail
from .naming import check_unique, name_field
from .rig import Parsed

SKIPPED_TABLES = ("metadata",)


def camera_tables(doc: dict[str, Any]) -> dict[str, Any]:
    """The tables holding cameras: ``doc["cameras"]`` when nested, else top-level tables."""
    nested = doc.get("cameras")
    if isinstance(nested, dict) and nested and all(isinstance(v, dict) for v in nested.values()):
        return nested
    return {k: v for k, v in doc.items() if isinstance(v, dict) and k not in SKIPPED_TABLES}


def read_pose2sim(path: Path, doc: dict[str, Any]) -> Parsed:
    """Cameras of a parsed Pose2Sim TOML document (file units)."""
    tables = camera_tables(doc)
    if not tables:
        raise fail(path, "no camera tables (expected [<camera>] tables with matrix, rotation, ...)")
    warnings: list[str] = []
    cams = [camera_from_table(path, t, name_field(path, t, k), warnings, extra={"source_name": k})
            for k, t in tables.items()]
    check_unique(path, [c.name for c in cams])
    return Parsed(cams, warnings)
