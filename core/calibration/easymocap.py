"""EasyMocap ``intri.yml`` + ``extri.yml`` (OpenCV FileStorage).

intri: ``names`` list, per camera ``K_<n>`` (3x3) and ``dist_<n>`` (1x5 k1 k2 p1 p2 k3), optional
``H_<n>`` / ``W_<n>``. extri: per camera ``Rot_<n>`` (3x3 world->camera; preferred) or ``R_<n>``
(Rodrigues), and ``T_<n>`` (3x1), so the centre is ``-Rot^T T``; metres.
Given either file, the other is the file of the same name with intri <-> extri in the same folder.
Without extri the cameras sit at the world origin with identity rotation, with a warning.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from .errors import fail
from .filestorage import FileStorage
from .image_size import size_from_principal_point
from .rig import IDENTITY_POSE, Parsed, make_camera
from .values import rotation_from

# Rot_n and R_n disagreeing by more than this (Frobenius) gives a warning.
ROT_MISMATCH = 1e-6


def partner(path: Path) -> Path:
    """The other file of the pair: ``intri.yml`` <-> ``extri.yml`` in the same folder."""
    name = path.name
    if "intri" in name:
        return path.with_name(name.replace("intri", "extri", 1))
    if "extri" in name:
        return path.with_name(name.replace("extri", "intri", 1))
    raise fail(path, "not an EasyMocap file name (expected 'intri' or 'extri' in it, e.g. intri.yml)")


def read_easymocap(path: Path) -> Parsed:
    """Cameras of an EasyMocap pair, given either file (file units)."""
    path = Path(path)
    is_extri = "extri" in path.name and "intri" not in path.name
    intri_path, extri_path = (partner(path), path) if is_extri else (path, partner(path))
    if not intri_path.is_file():
        raise fail(extri_path, f"no intrinsics file {intri_path.name} beside it")
    intri = FileStorage(intri_path)
    warnings: list[str] = []
    extri = FileStorage(extri_path) if extri_path.is_file() else None
    if extri is None:
        warnings.append(f"{intri_path.name}: extrinsics missing (no {extri_path.name} beside it); "
                        "cameras placed at the world origin with identity rotation")
    names = _names(intri, "K_")
    if extri is not None:
        for n in _names(extri, "T_"):
            if n not in names:
                raise fail(extri_path, f"not in {intri_path.name} (which has {', '.join(names)})", camera=n)
    cams, estimated = [], []
    for n in names:
        K = intri.array(f"K_{n}", n, (3, 3))
        dist = intri.array(f"dist_{n}", n) if intri.has(f"dist_{n}") else np.zeros(5)
        if intri.has(f"W_{n}") and intri.has(f"H_{n}"):
            size = (intri.number(f"W_{n}", n), intri.number(f"H_{n}", n))
        else:
            size = size_from_principal_point(K)
            estimated.append(f"'{n}' {size[0]}x{size[1]}")
        R, t = _pose(extri, n, warnings) if extri is not None else IDENTITY_POSE
        cams.append(make_camera(intri_path, n, K, dist, R, t, size, extra={"source_name": n}))
    if estimated:
        warnings.append(f"{intri_path.name}: image sizes not in the file, estimated from the principal "
                        f"points: {', '.join(estimated)}")
    return Parsed(cams, warnings)


def _names(fs: FileStorage, prefix: str) -> list[str]:
    if fs.has("names"):
        return fs.strings("names")
    names = [k[len(prefix):] for k in fs.keys if k.startswith(prefix)]
    if not names:
        raise fail(fs.path, f"no 'names' list and no {prefix}<name> entries")
    return names


def _pose(fs: FileStorage, n: str, warnings: list[str]) -> tuple[np.ndarray, np.ndarray]:
    key = fs.first_key(f"Rot_{n}", f"R_{n}")
    if key is None:
        raise fail(fs.path, f"no Rot_{n} or R_{n}", camera=n)
    R = rotation_from(fs.array(key, n, (3, 3) if key.startswith("Rot") else (3,)), fs.path, n, key, warnings)
    if key.startswith("Rot") and fs.has(f"R_{n}"):
        R_vec = cv2.Rodrigues(fs.array(f"R_{n}", n, (3,)).reshape(3, 1))[0]
        gap = float(np.linalg.norm(R_vec - R))
        if gap > ROT_MISMATCH:
            warnings.append(f"{fs.path.name}: camera '{n}': Rot_{n} and R_{n} differ by {gap:.2g}; using Rot_{n}")
    return R, fs.array(f"T_{n}", n, (3,))
