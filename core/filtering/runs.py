"""Split sampled frames into runs of consecutive frames (the gaps are untracked frames)."""

from __future__ import annotations

import numpy as np


def consecutive_runs(frames: np.ndarray) -> list[slice]:
    """Slices of ``frames`` (F,) increasing integer frame numbers where each step is exactly 1 frame.

    Raises ValueError for frames that are not integers or not strictly increasing.
    """
    f = np.asarray(frames, dtype=np.float64).reshape(-1)
    if f.size == 0:
        return []
    if not np.all(f == np.round(f)):
        raise ValueError(f"frames must be whole numbers, got {f[f != np.round(f)][:3].tolist()}")
    step = np.diff(f)
    if np.any(step <= 0):
        raise ValueError(f"frames must be strictly increasing (first bad step at index {int(np.argmax(step <= 0))})")
    breaks = np.flatnonzero(step != 1) + 1
    edges = np.concatenate([[0], breaks, [f.size]])
    return [slice(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:])]
