"""Fast gathers and scatters of whole (3,) float64 rows, the hot indexing of draping."""

from __future__ import annotations

import numpy as np

_ROW = np.dtype((np.void, 24))  # one (3,) float64 row as a scalar


def scatter_rows(dst: np.ndarray, index: np.ndarray, rows: np.ndarray) -> None:
    """``dst[index] = rows`` for a C-contiguous (N, 3) float64 array and (n,) integer indices.

    Copies whole 24-byte rows (several times faster than numpy's fancy assignment of (n, 3)
    rows; the same values, bit for bit).
    """
    if dst.dtype != np.float64 or dst.ndim != 2 or dst.shape[1] != 3 or not dst.flags.c_contiguous:
        raise ValueError(f"scatter_rows: dst must be a C-contiguous (N, 3) float64 array, got "
                         f"{dst.dtype} {dst.shape}")
    dst.view(_ROW)[index] = np.ascontiguousarray(rows, dtype=np.float64).reshape(-1, 3).view(_ROW)
