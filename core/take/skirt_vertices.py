"""``truth/skirt_vertices.npz``: the simulated skirt's world-space vertex positions per frame."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from .atomic import PARTIAL_PREFIX
from .errors import take_error

KEYS = ("frames", "vertices", "faces", "rings", "columns")


def write_skirt_vertices(path: Path | str, frames: np.ndarray, vertices: np.ndarray, faces: np.ndarray,
                         rings: int, columns: int) -> None:
    """Save (F,) frames, (F, V, 3) float32 world positions (metres), (M, 4) quad vertex indices.

    Vertex ``r * columns + c`` is ring ``r`` (0 = waist) and column ``c`` of the skirt's grid tube.
    """
    frames = np.asarray(frames, dtype=np.int64).reshape(-1)
    vertices = np.asarray(vertices, dtype=np.float32)
    if vertices.ndim != 3 or vertices.shape[2] != 3 or vertices.shape[0] != frames.size:
        raise ValueError(f"{path}: vertices must be (F={frames.size}, V, 3), got {vertices.shape}")
    if vertices.shape[1] != rings * columns:
        raise ValueError(f"{path}: {vertices.shape[1]} vertices but rings x columns = {rings} x {columns}")
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=PARTIAL_PREFIX, suffix=".npz", dir=path.parent)
    os.close(fd)
    try:
        np.savez_compressed(tmp, frames=frames, vertices=vertices, faces=np.asarray(faces, dtype=np.int32),
                            rings=np.int64(rings), columns=np.int64(columns))
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def read_skirt_vertices(path: Path | str) -> dict[str, np.ndarray]:
    """The arrays of :func:`write_skirt_vertices` (frames, vertices, faces, rings, columns)."""
    path = Path(path)
    try:
        with np.load(path) as z:
            missing = [k for k in KEYS if k not in z.files]
            if missing:
                raise take_error(path, f"missing arrays {missing}")
            out = {k: z[k] for k in KEYS}
    except (OSError, ValueError) as exc:
        raise take_error(path, f"cannot read ({exc})") from None
    if out["vertices"].shape[:1] != out["frames"].shape:
        raise take_error(path, f"{out['vertices'].shape} vertices for {out['frames'].size} frames", "vertices")
    return out
