"""Fast gathers and scatters of whole (3,) float64 rows, the hot indexing of draping."""

from __future__ import annotations

import numpy as np

_ROW = np.dtype((np.void, 24))  # one (3,) float64 row as a scalar


class RowWriter:
    """``dst[index] = rows`` into one C-contiguous (N, 3) float64 array, checked once (a loop's many scatters).

    Copies whole 24-byte rows (several times faster than numpy's fancy assignment of (n, 3)
    rows; the same values, bit for bit).
    """

    def __init__(self, dst: np.ndarray) -> None:
        if dst.dtype != np.float64 or dst.ndim != 2 or dst.shape[1] != 3 or not dst.flags.c_contiguous:
            raise ValueError(f"scatter_rows: dst must be a C-contiguous (N, 3) float64 array, got "
                             f"{dst.dtype} {dst.shape}")
        self._rows = dst.view(_ROW)

    def __call__(self, index: np.ndarray, rows: np.ndarray) -> None:
        """(n,) integer indices, (n, 3) rows (copied to contiguous float64 first if they are not)."""
        if rows.dtype != np.float64 or rows.ndim != 2 or rows.strides[1] != 8:
            rows = np.ascontiguousarray(rows, dtype=np.float64).reshape(-1, 3)
        self._rows[index] = rows.view(_ROW)


def scatter_rows(dst: np.ndarray, index: np.ndarray, rows: np.ndarray) -> None:
    """``dst[index] = rows`` for a C-contiguous (N, 3) float64 array and (n,) integer indices (see RowWriter)."""
    RowWriter(dst)(index, np.asarray(rows))
