"""Writing cameras to a Pose2Sim ``Calib.toml`` at full float precision.

One ``[<name>]`` table per camera (key quoted when not a bare TOML key) with ``name``, ``size``
[w, h], ``matrix``, ``distortions``, ``rotation`` (Rodrigues world->camera), ``translation``
(metres) and ``fisheye``, then ``[metadata] adjusted = false, error = 0.0`` as Pose2Sim writes.
Floats use ``repr`` (shortest exact round trip).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import cv2
import numpy as np

from ..camera import Camera
from .errors import fail
from .naming import check_unique

BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")
RESERVED = ("metadata",)


def export_pose2sim(cameras: list[Camera], path: Path | str) -> None:
    """Write ``cameras`` (metres) as a Pose2Sim TOML file at ``path``."""
    path = Path(path)
    if not cameras:
        raise fail(path, "no cameras to export")
    names = [c.name for c in cameras]
    check_unique(path, names)
    for n in names:
        if n in RESERVED:
            raise fail(path, f"the name {n!r} is reserved for Pose2Sim's metadata table", camera=n)
    text = "\n".join(camera_toml(c) for c in cameras) + "\n[metadata]\nadjusted = false\nerror = 0.0\n"
    try:
        path.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise fail(path, f"cannot write ({exc.strerror})") from None


def camera_toml(cam: Camera) -> str:
    """The TOML table of one camera."""
    rvec = cv2.Rodrigues(cam.R)[0].reshape(3)
    rows = ", ".join(_floats(row) for row in cam.K)
    return (f"[{toml_key(cam.name)}]\n"
            f"name = {toml_string(cam.name)}\n"
            f"size = [ {cam.size[0]}, {cam.size[1]}]\n"
            f"matrix = [ {rows}]\n"
            f"distortions = {_floats(cam.dist)}\n"
            f"rotation = {_floats(rvec)}\n"
            f"translation = {_floats(cam.t)}\n"
            f"fisheye = {'true' if cam.fisheye else 'false'}\n")


def toml_key(name: str) -> str:
    """``name`` as a TOML table key: bare when possible, else a quoted basic string."""
    return name if BARE_KEY.fullmatch(name) else toml_string(name)


def toml_string(s: str) -> str:
    """A TOML basic string (JSON escaping is valid TOML for non-surrogate text)."""
    return json.dumps(s, ensure_ascii=False)


def _floats(values: np.ndarray) -> str:
    return "[ " + ", ".join(repr(float(v)) for v in np.asarray(values).reshape(-1)) + "]"
