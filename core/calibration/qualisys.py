"""Qualisys QTM calibration export ``*.qca.txt`` (XML).

Per ``<camera serial=...>``:

- ``<transform x y z r11..r33>``: the camera pose in the world, position in millimetres. With
  ``M = [[r11 r12 r13], [r21 r22 r23], [r31 r32 r33]]``, ``M^T`` is camera->world for a camera
  frame whose y points up and z backwards (out of the lens). OpenCV's camera (y down, z forward)
  is that frame turned 180 degrees about x, so world->camera is ``R = diag(1, -1, -1) @ M`` and
  ``t = -R @ [x, y, z]`` (Pose2Sim's calib_qca_to_toml does the same).
- ``<intrinsic>``: ``focalLengthU/V``, ``centerPointU/V`` in 1/64 pixel (divided by 64); the
  principal point is made relative to ``<fov_video>``'s left/top; OpenCV distortion
  ``radialDistortion1 2`` = k1 k2, ``tangentalDistortion1 2`` = p1 p2, ``radialDistortion3`` = k3,
  taken as they are (not divided by 64).
- image size from ``<fov_video>``: (right - left + 1, bottom - top + 1).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from .errors import fail
from .naming import check_unique
from .rig import Parsed, make_camera
from .tomlfile import read_text
from .values import as_float

SUBPIXEL = 64.0
QUALISYS_TO_OPENCV_CAMERA = np.diag([1.0, -1.0, -1.0])
UNITS_REASON = "Qualisys QCA positions are millimetres by definition"


def read_qualisys(path: Path) -> Parsed:
    """Cameras of a Qualisys ``.qca.txt`` file (millimetres)."""
    text = read_text(path)
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise fail(path, f"invalid XML: {exc}") from None
    elements = root.findall("cameras/camera")
    if not elements:
        raise fail(path, "no cameras (expected <cameras><camera ...> elements)")
    warnings: list[str] = []
    cams = [_camera(path, el, i, warnings) for i, el in enumerate(elements)]
    check_unique(path, [c.name for c in cams])
    return Parsed(cams, warnings, units="mm", units_reason=UNITS_REASON)


def _camera(path: Path, el: ET.Element, index: int, warnings: list[str]):
    name = el.get("serial") or f"camera{index + 1}"

    def child(tag: str) -> ET.Element:
        found = el.find(tag)
        if found is None:
            raise fail(path, "missing", camera=name, field=f"<{tag}>")
        return found

    def num(node: ET.Element, attr: str) -> float:
        value = node.get(attr)
        if value is None:
            raise fail(path, "missing", camera=name, field=f"<{node.tag}> {attr}")
        return as_float(value, path, name, f"<{node.tag}> {attr}")

    tr, intr, fov = child("transform"), child("intrinsic"), child("fov_video")
    M = np.array([[num(tr, f"r{i}{j}") for j in (1, 2, 3)] for i in (1, 2, 3)])
    position = np.array([num(tr, a) for a in ("x", "y", "z")])
    R = QUALISYS_TO_OPENCV_CAMERA @ M
    left, top = num(fov, "left"), num(fov, "top")
    size = (num(fov, "right") - left + 1, num(fov, "bottom") - top + 1)
    K = np.array([[num(intr, "focalLengthU") / SUBPIXEL, 0.0, num(intr, "centerPointU") / SUBPIXEL - left],
                  [0.0, num(intr, "focalLengthV") / SUBPIXEL, num(intr, "centerPointV") / SUBPIXEL - top],
                  [0.0, 0.0, 1.0]])
    dist = np.array([num(intr, "radialDistortion1"), num(intr, "radialDistortion2"),
                     num(intr, "tangentalDistortion1"), num(intr, "tangentalDistortion2"),
                     num(intr, "radialDistortion3")])
    if intr.get("skew") not in (None, "") and num(intr, "skew") != 0:
        warnings.append(f"{path.name}: camera '{name}': skew {intr.get('skew')} ignored")
    extra: dict = {"source_name": name, "model": el.get("model", "")}
    if el.get("avg-residual"):
        extra["error"] = as_float(el.get("avg-residual"), path, name, "avg-residual")
    return make_camera(path, name, K, dist, R, -R @ position, size, extra=extra)
