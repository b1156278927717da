"""Calibration format detection from a file's content (not its extension).

Rules, in order:

1. Text starting with ``<`` and holding a ``<calibration`` or ``<camera`` element: ``qualisys``.
2. OpenCV FileStorage (``%YAML`` header, ``!!opencv-matrix``, or JSON ``{``): ``easymocap`` when it
   has ``K_<n>`` (intri) or ``T_<n>`` / ``R_<n>`` / ``Rot_<n>`` (extri) entries, ``opencv`` when it
   has a camera matrix key (``Camera_Matrix``, ``camera_matrix``, ...).
3. TOML (any text with a ``[table]`` line, or a ``.toml`` file):
   ``[cameras.N]`` tables, or ``[cam_N]`` tables with ``cam_id``: ``caliscope`` (numeric N or
   Caliscope keys ``cam_id`` / ``ignore`` / ``rotation_count``), else nested ``pose2sim``;
   ``[cam_N]`` tables with a ``fisheye`` key: ``pose2sim``; ``[cam_N]`` tables with FreeMoCap
   metadata (``charuco_square_size``, ``charuco_board_object``, ...): ``freemocap``;
   other ``[cam_N]`` tables: ``anipose``; other tables with ``matrix``: ``pose2sim``.
Anything else raises CalibrationError.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from .anipose import cam_keys
from .errors import fail
from .filestorage import FileStorage
from .opencv_single import MATRIX_KEYS
from .tomlfile import read_text, read_toml

FORMATS = ("pose2sim", "anipose", "freemocap", "caliscope", "easymocap", "qualisys", "opencv")
CALISCOPE_KEYS = ("cam_id", "ignore", "rotation_count")
FREEMOCAP_METADATA = ("charuco_square_size", "charuco_board_object", "path_to_recorded_videos",
                      "date_time_calibrated")
EASYMOCAP_KEY = re.compile(r"(K|dist|Rot|R|T)_.+")


def detect_format(path: Path | str) -> str:
    """One of ``FORMATS`` for the file at ``path``, judged from its content."""
    path = Path(path)
    text = read_text(path)
    head = text.lstrip()
    if head.startswith("<"):
        if re.search(r"<(calibration|camera)[\s>/]", text):
            return "qualisys"
        raise fail(path, "unknown calibration format: XML without <calibration> or <camera> elements "
                   "(Qualisys .qca.txt expected)")
    if head.startswith(("%YAML", "{")) or "!!opencv-matrix" in text:
        return _filestorage_kind(path)
    if path.suffix.lower() == ".toml" or re.search(r"^\s*\[[^\]]+\]\s*(#.*)?$", text, re.MULTILINE):
        return toml_kind(path, read_toml(path))
    raise fail(path, f"unknown calibration format (not XML, OpenCV FileStorage or TOML); "
               f"supported: {', '.join(FORMATS)}")


def toml_kind(path: Path, doc: dict[str, Any]) -> str:
    """Which TOML layout ``doc`` is (see module docstring)."""
    nested = doc.get("cameras")
    if isinstance(nested, dict) and nested and all(isinstance(v, dict) for v in nested.values()):
        caliscope = all(k.isdigit() for k in nested) or any(_has_any(v, CALISCOPE_KEYS) for v in nested.values())
        return "caliscope" if caliscope else "pose2sim"
    keys = cam_keys(doc)
    if keys:
        tables = [doc[k] for k in keys]
        if any("cam_id" in t for t in tables):
            return "caliscope"
        if any("fisheye" in t for t in tables):
            return "pose2sim"
        meta = doc.get("metadata")
        if isinstance(meta, dict) and _has_any(meta, FREEMOCAP_METADATA):
            return "freemocap"
        return "anipose"
    if any(isinstance(v, dict) and "matrix" in v for v in doc.values()):
        return "pose2sim"
    raise fail(path, "unknown calibration format: TOML without camera tables ([<camera>] with matrix, "
               "[cam_N] or [cameras.N])")


def _filestorage_kind(path: Path) -> str:
    fs = FileStorage(path)
    if any(EASYMOCAP_KEY.fullmatch(k) for k in fs.keys):
        return "easymocap"
    if fs.first_key(*MATRIX_KEYS):
        return "opencv"
    raise fail(path, "unknown calibration format: OpenCV FileStorage without K_<n> (EasyMocap) or "
               f"{MATRIX_KEYS[0]} (OpenCV single camera)")


def _has_any(table: dict[str, Any], keys: tuple[str, ...]) -> bool:
    return any(k in table for k in keys)
