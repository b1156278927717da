"""``truth/angles.csv``: per-frame joint angles, conventions in '#' header lines."""

from __future__ import annotations

from pathlib import Path
from typing import Mapping

import numpy as np

from ..angles import ANGLE_COLUMNS
from ..angles import joints as _joints
from .atomic import write_text_atomic
from .errors import take_error

INDEX_COLUMNS = ("frame", "time_s")


def conventions_header() -> str:
    """The angle conventions (the docstring of core.angles.joints) as '#' comment lines."""
    text = (_joints.__doc__ or "").strip().splitlines()
    lines = ["DrapeCap ground-truth joint angles. Units: metres (pelvis_x/y/z), degrees (the rest),",
             "seconds (time_s = (frame - frame_start) / fps)."] + text
    return "\n".join(f"# {ln}".rstrip() for ln in lines) + "\n"


def write_angles_csv(path: Path | str, frames: np.ndarray, fps: float, values: Mapping[str, np.ndarray]) -> None:
    """Write one row per frame: ``frame, time_s`` then every column of ANGLE_COLUMNS.

    Args:
        frames: (F,) integer frame numbers.
        fps: frames per second (time_s counts from the first frame).
        values: column -> (F,) values (as from core.angles.body_angles).
    """
    frames = np.asarray(frames, dtype=np.int64).reshape(-1)
    missing = [c for c in ANGLE_COLUMNS if c not in values]
    if missing:
        raise KeyError(f"{path}: angle columns missing: {missing}")
    data = np.stack([np.asarray(values[c], dtype=np.float64).reshape(-1) for c in ANGLE_COLUMNS], axis=1)
    if data.shape[0] != frames.size:
        raise ValueError(f"{path}: {frames.size} frames but {data.shape[0]} rows of angles")
    times = (frames - frames[0]) / float(fps) if frames.size else frames
    rows = [",".join([str(int(f)), repr(float(t))] + [repr(float(v)) for v in row])
            for f, t, row in zip(frames, times, data)]
    write_text_atomic(path, conventions_header() + ",".join(INDEX_COLUMNS + ANGLE_COLUMNS) + "\n"
                      + "\n".join(rows) + ("\n" if rows else ""))


def read_angles_csv(path: Path | str) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Returns (F,) frame numbers and column -> (F,) float values (including time_s)."""
    path = Path(path)
    try:
        lines = [ln for ln in path.read_text(encoding="utf-8").splitlines() if ln and not ln.startswith("#")]
    except OSError as exc:
        raise take_error(path, f"cannot read ({exc.strerror or exc})") from None
    if not lines:
        raise take_error(path, "no header row")
    header = lines[0].split(",")
    if header[0] != "frame":
        raise take_error(path, f"first column must be 'frame', got {header[0]!r}", "header")
    rows = []
    for number, ln in enumerate(lines[1:], start=2):
        cells = ln.split(",")
        if len(cells) != len(header):
            raise take_error(path, f"{len(cells)} values, header has {len(header)}", f"data row {number - 1}")
        try:
            rows.append([float(x) for x in cells])
        except ValueError as exc:
            raise take_error(path, f"non-numeric value ({exc})", f"data row {number - 1}") from None
    data = np.array(rows, dtype=np.float64).reshape(-1, len(header))
    return data[:, 0].astype(np.int64), {name: data[:, i] for i, name in enumerate(header) if i > 0}
