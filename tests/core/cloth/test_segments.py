"""core/cloth/segments.py: which fixed point each particle swings about."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.cloth.segments import find_segments, hanging_pivots


def _grid(R: int, C: int) -> np.ndarray:
    i, j = np.meshgrid(np.arange(R), np.arange(C), indexing="ij")
    return np.stack([j * 0.1, np.zeros((R, C)), -i * 0.1], axis=-1).astype(float)


class TestFindSegments:
    def test_tail_head_frozen_and_loose(self) -> None:
        R, C = 6, 3
        P = _grid(R, C)
        fixed = np.zeros((R, C), bool)
        fixed[0, 0] = fixed[3, 0] = True  # column 0: frozen 1-2, tail 4-5
        fixed[2, 1] = True                # column 1: head 0-1, tail 3-5; column 2 loose
        seg = find_segments(fixed, P)
        np.testing.assert_array_equal(seg.seg[:, 0], [-1, -1, -1, -1, 0, 0])
        np.testing.assert_array_equal(seg.seg[:, 1], [4, 4, -1, 1, 1, 1])
        np.testing.assert_array_equal(seg.seg[:, 2], [2] * 6)
        assert seg.pivot_index[0] == 3 * C + 0 and seg.pivot_index[1] == 2 * C + 1
        assert seg.pivot_index[C + 1] == 2 * C + 1
        np.testing.assert_array_equal(seg.key[:, 1], [2, 1, np.inf, 1, 2, 3])
        np.testing.assert_allclose(seg.far[1], P[5, 1])
        np.testing.assert_allclose(seg.far[C + 1], P[0, 1])
        # the loose column hangs from the nearest fixed particle of the grid: (2, 1)
        assert seg.pivot_index[2] == 2 * C + 1
        assert not seg.valid[C + 0] and not seg.valid[C + 2]

    def test_needs_a_fixed_particle(self) -> None:
        with pytest.raises(ValueError, match="no fixed particle"):
            find_segments(np.zeros((3, 3), bool), _grid(3, 3))


class TestHangingPivots:
    def test_nearest_fixed_above_else_below(self) -> None:
        R, C = 5, 2
        fixed = np.zeros((R, C), bool)
        fixed[0, 0] = fixed[3, 0] = True
        fixed[2, 1] = True
        piv = hanging_pivots(fixed, _grid(R, C))
        np.testing.assert_array_equal(piv[:, 0], [0, 0, 0, 6, 6])
        np.testing.assert_array_equal(piv[:, 1], [5, 5, 5, 5, 5])
