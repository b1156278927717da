"""Which fixed point every free particle of a grid swings about.

Each grid column is a kinematic chain (string).  Given the fixed mask, a column splits into
  * a *tail*: the particles below (higher ring index than) its lowest fixed particle, pivoting
    about that fixed particle (for a skirt: the part hanging below the last body contact);
  * a *head*: the particles above its highest fixed particle, pivoting about it (only for
    grids not pinned at ring 0, e.g. the cloth of Fig. 5);
  * *frozen* particles between two fixed particles of the column (taut, they do not move);
  * a column with no fixed particle at all is one segment pivoting about the fixed particle of
    the grid nearest to it ("the nearest in the grid").
A segment rotates rigidly, so distances inside a column are preserved exactly.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .fastnp import any_true, true_indices


@dataclass
class Segments:
    """Segment layout of a (R, C) grid; S = 2 C segments (id c: tail or loose column c, C + c: head c).

    Attributes:
        seg: (R, C) segment id of each particle, -1 for fixed and frozen particles.
        pivot: (S, 3) pivot positions; pivot_index: (S,) flat particle index of the pivot, -1 if unused.
        far: (S, 3) position of the segment's particle farthest along the chain from the pivot;
            far_index: (S,) its flat index, -1 if unused.
        key: (R, C) chain order from the pivot (smaller = closer), inf outside segments.
        valid: (S,) segment has particles.
    """

    seg: np.ndarray
    pivot: np.ndarray
    pivot_index: np.ndarray
    far: np.ndarray
    far_index: np.ndarray
    key: np.ndarray
    valid: np.ndarray
    loose: bool = False
    _members: tuple | None = field(default=None, repr=False, compare=False)

    def members(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Particles in segments, in flat (ring-major) order: (n,) flat indices ``i * C + j``, (n,)
        segment ids and (n,) chain keys (computed once per layout)."""
        if self._members is None:
            idx = true_indices(self.seg >= 0)
            self._members = (idx, self.seg.reshape(-1).take(idx), self.key.reshape(-1).take(idx))
        return self._members

    def refreshed(self, P: np.ndarray) -> "Segments":
        """The same layout with pivot and far-end positions re-read from (R, C, 3) positions
        (valid while the fixed mask is unchanged and no column is loose)."""
        flat = P.reshape(-1, 3)
        v = self.valid[:, None]
        return Segments(self.seg, np.where(v, flat.take(np.maximum(self.pivot_index, 0), axis=0), 0.0),
                        self.pivot_index, np.where(v, flat.take(np.maximum(self.far_index, 0), axis=0), 0.0),
                        self.far_index, self.key, self.valid, self.loose, self.members())


def column_extent(fixed: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(C,) has-fixed flags, first fixed ring (R if none) and last fixed ring (-1 if none)."""
    R = fixed.shape[0]
    has = fixed.any(axis=0)
    first = np.where(has, np.argmax(fixed, axis=0), R)
    last = np.where(has, R - 1 - np.argmax(fixed[::-1], axis=0), -1)
    return has, first, last


def find_segments(fixed: np.ndarray, P: np.ndarray) -> Segments:
    """Segments of a grid with fixed mask (R, C) and positions (R, C, 3); needs a fixed particle."""
    R, C = fixed.shape
    if not any_true(fixed):
        raise ValueError("find_segments: the grid has no fixed particle to hang from")
    rows = np.arange(R)[:, None]
    cols = np.arange(C)
    has, first, last = column_extent(fixed)
    tail = (rows > last) & has
    head = (rows < first) & has
    seg = np.where(tail, cols, np.where(head, C + cols, -1)).astype(np.int64)
    key = np.where(tail, rows - last, np.where(head, first - rows, np.inf)).astype(float)
    t_ok = has & (last < R - 1)
    h_ok = has & (first > 0)
    pivot_index = np.concatenate([np.where(t_ok, last * C + cols, -1), np.where(h_ok, first * C + cols, -1)])
    far_index = np.concatenate([np.where(t_ok, (R - 1) * C + cols, -1), np.where(h_ok, cols, -1)])
    pivot_index, far_index = pivot_index.astype(np.int64), far_index.astype(np.int64)
    flat = P.reshape(-1, 3)
    loose = np.nonzero(~has)[0]
    if loose.size:
        fixed_idx = np.nonzero(fixed.reshape(-1))[0]
        Q = P[:, loose].reshape(-1, 3)  # (R * L, 3), ring-major
        d2 = np.sum((Q[:, None, :] - flat[fixed_idx][None, :, :]) ** 2, axis=-1)
        best = d2.reshape(R, loose.size, -1).min(axis=2)  # (R, L) distance to nearest fixed
        near_row = np.argmin(best, axis=0)  # (L,) particle of each column closest to the grid's fixed set
        near_pt = P[near_row, loose]
        piv = fixed_idx[np.argmin(np.sum((near_pt[:, None] - flat[fixed_idx][None]) ** 2, -1), axis=1)]
        pivot_index[loose] = piv
        dist = np.linalg.norm(P[:, loose] - flat[piv][None], axis=-1)  # (R, L)
        far_index[loose] = np.argmax(dist, axis=0) * C + loose
        seg[:, loose] = loose[None, :]
        key[:, loose] = dist
    valid = pivot_index >= 0
    pivot = np.where(valid[:, None], flat[np.maximum(pivot_index, 0)], 0.0)
    far = np.where(valid[:, None], flat[np.maximum(far_index, 0)], 0.0)
    return Segments(seg, pivot, pivot_index, far, far_index, key, valid, bool(loose.size))


def hanging_pivots(fixed: np.ndarray, P: np.ndarray) -> np.ndarray:
    """(R, C) flat index of the fixed particle each particle hangs from (itself if fixed).

    Free and frozen particles hang from the nearest fixed particle above them in their column;
    particles above a column's first fixed particle from that one; loose columns from the
    nearest fixed particle of the grid.
    """
    R, C = fixed.shape
    rows = np.broadcast_to(np.arange(R)[:, None], (R, C))
    above = np.maximum.accumulate(np.where(fixed, rows, -1), axis=0)
    below = np.minimum.accumulate(np.where(fixed, rows, R)[::-1], axis=0)[::-1]
    row = np.where(above >= 0, above, below)
    out = row * C + np.arange(C)[None, :]
    loose = ~fixed.any(axis=0)
    if loose.any():
        seg = find_segments(fixed, P)
        out[:, loose] = seg.pivot_index[np.nonzero(loose)[0]][None, :]
    return out
