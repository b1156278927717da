"""A single-camera OpenCV FileStorage calibration (e.g. OpenCV's calibration sample output).

``Camera_Matrix`` / ``camera_matrix`` (3x3), ``Distortion_Coefficients`` / ``distortion_coefficients``
(4, 5 or 8 values), ``image_Width`` / ``image_width`` and ``image_Height`` / ``image_height``.
Intrinsics only: one camera, named after the file stem, at the origin with identity rotation.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .errors import fail
from .filestorage import FileStorage
from .image_size import size_from_principal_point
from .rig import IDENTITY_POSE, Parsed, make_camera

MATRIX_KEYS = ("Camera_Matrix", "camera_matrix", "cameraMatrix", "K")
DIST_KEYS = ("Distortion_Coefficients", "distortion_coefficients", "distCoeffs", "dist_coeffs", "D")
WIDTH_KEYS = ("image_Width", "image_width", "imageWidth", "width")
HEIGHT_KEYS = ("image_Height", "image_height", "imageHeight", "height")


def read_opencv(path: Path) -> Parsed:
    """The one camera of an OpenCV single-camera calibration file."""
    fs = FileStorage(path)
    name = Path(path).name.split(".")[0]
    k_key = fs.first_key(*MATRIX_KEYS)
    if k_key is None:
        raise fail(path, f"missing (expected one of {', '.join(MATRIX_KEYS)})", field="camera matrix")
    K = fs.array(k_key, name, (3, 3))
    d_key = fs.first_key(*DIST_KEYS)
    dist = fs.array(d_key, name) if d_key else np.zeros(0)
    w_key, h_key = fs.first_key(*WIDTH_KEYS), fs.first_key(*HEIGHT_KEYS)
    warnings = [f"{Path(path).name}: intrinsics only; camera '{name}' placed at the origin with identity rotation"]
    if w_key and h_key:
        size = (fs.number(w_key, name), fs.number(h_key, name))
    else:
        size = size_from_principal_point(K)
        warnings.append(f"{Path(path).name}: camera '{name}': image size not in the file; "
                        f"{size[0]}x{size[1]} estimated from the principal point")
    R, t = IDENTITY_POSE
    return Parsed([make_camera(path, name, K, dist, R, t, size)], warnings)
