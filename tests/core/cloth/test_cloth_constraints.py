"""core/cloth/constraints.py: pulling stretched free edges back (paper Fig. 8)."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.cloth.grid import edge_lengths, skirt_from_measures
from drapecap.core.cloth.constraints import free_edge_stretch, reconstrain

MAX_STRETCH = 1.1  # the pinned threshold: no free edge longer than 1.1 x rest afterwards


def _stretched(seed: int = 0, columns: int = 24):
    g = skirt_from_measures(0.8, 1.4, 0.6, 12, columns)
    rng = np.random.default_rng(seed)
    fixed = np.zeros((12, columns), bool)
    fixed[0] = True
    fixed[5, ::6] = True  # a few contacts on the body
    P = g.local.copy()
    P[~fixed] += rng.normal(0, 0.03, (np.count_nonzero(~fixed), 3))  # 3 cm noise vs ~4 cm edges
    return g, fixed, P


class TestReconstrain:
    @pytest.mark.parametrize("columns", [24, 25])  # even and odd rings (wrap-around edge)
    def test_no_free_edge_beyond_threshold(self, columns) -> None:
        g, fixed, P = _stretched(columns=columns)
        assert free_edge_stretch(P, fixed, g.rest_vertical, g.rest_horizontal) > 1.5
        Q, sweeps = reconstrain(P, ~fixed, g.rest_vertical, g.rest_horizontal, MAX_STRETCH, 200)
        assert 0 < sweeps < 200
        v, h = edge_lengths(Q)
        free_v = ~fixed[1:] | ~fixed[:-1]
        free_h = ~fixed | ~np.roll(fixed, -1, axis=1)
        assert np.all(v[free_v] <= MAX_STRETCH * g.rest_vertical[free_v] + 1e-12)
        assert np.all(h[free_h] <= MAX_STRETCH * g.rest_horizontal[free_h] + 1e-12)
        np.testing.assert_array_equal(Q[fixed], P[fixed])  # fixed points do not move

    def test_compressed_cloth_is_left_alone(self) -> None:
        g = skirt_from_measures(0.8, 1.4, 0.6, 12, 24)
        small = 0.8 * g.local  # every edge at 0.8 x rest: cloth may fold, nothing to do
        fixed = np.zeros((12, 24), bool)
        fixed[0] = True
        Q, sweeps = reconstrain(small, ~fixed, g.rest_vertical, g.rest_horizontal, MAX_STRETCH)
        np.testing.assert_array_equal(Q, small)
        assert sweeps == 0

    def test_nothing_movable(self) -> None:
        g, fixed, P = _stretched(2)
        Q, sweeps = reconstrain(P, np.zeros((12, 24)), g.rest_vertical, g.rest_horizontal, MAX_STRETCH)
        np.testing.assert_array_equal(Q, P)
        assert sweeps == 0

    def test_bad_shapes(self) -> None:
        g, fixed, P = _stretched()
        with pytest.raises(ValueError, match="rest lengths"):
            reconstrain(P, ~fixed, g.rest_vertical[1:], g.rest_horizontal)
        with pytest.raises(ValueError, match="target"):
            reconstrain(P, ~fixed, g.rest_vertical, g.rest_horizontal, 1.1, target=1.2)


class TestFreeEdgeStretch:
    def test_ignores_edges_between_fixed_particles(self) -> None:
        g = skirt_from_measures(0.8, 1.4, 0.6, 4, 8)
        P = g.local.copy()
        P[0] *= 2.0  # the waistband ring stretched, but it is all fixed
        fixed = np.zeros((4, 8), bool)
        fixed[0] = True
        # only the ring 0 -> ring 1 edges (free lower end) count
        v, _ = edge_lengths(P)
        assert free_edge_stretch(P, fixed, g.rest_vertical, g.rest_horizontal) == pytest.approx(
            (v[0] / g.rest_vertical[0]).max())
