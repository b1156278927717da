"""core/cloth/constraints.py: pulling stretched free edges back (paper Fig. 8)."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.cloth.collision import CollisionBody
from drapecap.core.cloth.constraints import contacts_too_far, free_edge_stretch, reconstrain
from drapecap.core.cloth.grid import edge_lengths, skirt_from_measures
from drapecap.core.cloth.primitives import capped_cylinder_sd, cylinder_mesh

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


def _two_contacts(pull: float):
    """A 6 x 12 skirt pinned at ring 0 with two contacts in ring 3 (columns 2 and 4), one free particle between
    them, the second contact moved ``pull`` times its rest distance away: fixed mask, positions, rest lengths."""
    g = skirt_from_measures(0.8, 1.4, 0.6, 6, 12)
    fixed = np.zeros((6, 12), bool)
    fixed[0] = True
    fixed[3, [2, 4]] = True
    P = g.local.copy()
    P[3, 4] += pull * (P[3, 4] - P[3, 3])
    return fixed, P, g.rest_vertical, g.rest_horizontal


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

    def test_over_relaxation_needs_fewer_sweeps(self) -> None:
        g, fixed, P = _stretched(1)
        _, plain = reconstrain(P, ~fixed, g.rest_vertical, g.rest_horizontal, MAX_STRETCH, 200)
        Q, relaxed = reconstrain(P, ~fixed, g.rest_vertical, g.rest_horizontal, MAX_STRETCH, 200, relaxation=1.5)
        assert 0 < relaxed < plain < 200
        assert free_edge_stretch(Q, fixed, g.rest_vertical, g.rest_horizontal) <= MAX_STRETCH + 1e-12

    def test_momentum_needs_fewer_sweeps_far_from_the_threshold(self) -> None:
        # a skirt whose hem ring is pulled 3x apart: plain sweeps carry the correction one edge a sweep
        g = skirt_from_measures(0.8, 1.4, 0.6, 12, 24)
        fixed = np.zeros((12, 24), bool)
        fixed[0] = True
        P = g.local.copy()
        P[6:] *= [3.0, 3.0, 1.0]
        rv, rh = g.rest_vertical, g.rest_horizontal
        assert free_edge_stretch(P, fixed, rv, rh) > 2.5
        plain, n_plain = reconstrain(P, ~fixed, rv, rh, MAX_STRETCH, 300, relaxation=1.5)
        fast, n_fast = reconstrain(P, ~fixed, rv, rh, MAX_STRETCH, 300, relaxation=1.5, momentum=0.5,
                                   momentum_above=2.0)
        assert n_fast < 0.8 * n_plain < 240
        for Q in (plain, fast):
            assert free_edge_stretch(Q, fixed, rv, rh) <= MAX_STRETCH + 1e-12
            np.testing.assert_array_equal(Q[fixed], P[fixed])  # momentum moves only movable particles
        # below momentum_above (here: never reached) the sweeps are the plain ones, bit for bit
        same, n_same = reconstrain(P, ~fixed, rv, rh, MAX_STRETCH, 300, relaxation=1.5, momentum=0.5,
                                   momentum_above=100.0)
        assert n_same == n_plain
        np.testing.assert_array_equal(same, plain)
        with pytest.raises(ValueError, match="momentum"):
            reconstrain(P, ~fixed, rv, rh, momentum=1.0)

    def test_stall_weights_equal_to_the_weights_change_nothing(self) -> None:
        # (the draping's case of contacts sliding from the first sweep): no switch, and no reset of the stall
        # history that let infeasible sweeps run on (two held contacts 3.5x their chain apart: 6 sweeps, not 22)
        fixed, P, rv, rh = _two_contacts(2.5)
        alone = reconstrain(P, ~fixed, rv, rh, MAX_STRETCH, 40)
        same = reconstrain(P, ~fixed, rv, rh, MAX_STRETCH, 40, stall_weights=(~fixed).astype(float))
        assert alone[1] == same[1] < 10
        np.testing.assert_array_equal(alone[0], same[0])

    def test_stall_weights_let_contacts_slide(self) -> None:
        fixed, P, rv, rh = _two_contacts(0.8)  # one free particle pulled 1.8 x its rest distance apart
        assert contacts_too_far(P, fixed, rv, rh, MAX_STRETCH)
        held, _ = reconstrain(P, ~fixed, rv, rh, MAX_STRETCH, 200)
        assert free_edge_stretch(held, fixed, rv, rh) > 1.3  # the free particle alone cannot bridge it
        slide = np.where(fixed, 0.3, 1.0)
        slide[0] = 0.0  # the waistband stays
        Q, sweeps = reconstrain(P, ~fixed, rv, rh, MAX_STRETCH, 200, stall_weights=slide)
        assert sweeps < 200
        assert free_edge_stretch(Q, fixed, rv, rh) <= MAX_STRETCH + 1e-12
        assert np.linalg.norm(Q[3, 4] - P[3, 4]) > 0.01  # the contact slid
        np.testing.assert_array_equal(Q[0], P[0])

    def test_giving_up_when_out_of_reach(self) -> None:
        # two contacts 3.5 x their chain's rest length apart, sliding slowly (weight 0.006): the full budget
        # ends far above the threshold anyway (2.14), so the rule stops early
        fixed, P, rv, rh = _two_contacts(2.5)
        slow = np.where(fixed, 0.006, 1.0)
        slow[0] = 0.0
        full, n_full = reconstrain(P, slow, rv, rh, MAX_STRETCH, 60)
        early, n_early = reconstrain(P, slow, rv, rh, MAX_STRETCH, 60, give_up_after=10)
        assert n_full == 60 and 10 <= n_early < 20
        assert MAX_STRETCH < free_edge_stretch(full, fixed, rv, rh) < free_edge_stretch(early, fixed, rv, rh)
        # contacts sliding fast enough to meet the threshold within the budget: never given up on
        quick = np.where(fixed, 0.04, 1.0)
        quick[0] = 0.0
        a = reconstrain(P, quick, rv, rh, MAX_STRETCH, 60)
        b = reconstrain(P, quick, rv, rh, MAX_STRETCH, 60, give_up_after=5)
        assert a[1] == b[1] < 60
        np.testing.assert_array_equal(a[0], b[0])
        assert free_edge_stretch(b[0], fixed, rv, rh) <= MAX_STRETCH + 1e-12

    def test_a_pull_across_a_limb_stops_at_it(self) -> None:
        # a free particle at x = +0.15 tied (rest 5 cm) to a fixed one at x = -0.15 across a
        # vertical cylinder of radius 8 cm: the straight pull would carry it through the limb
        V, F = cylinder_mesh([0.0, 0, 0], [0.0, 0, 1.0], 0.08, rings=21, segments=48)
        body = CollisionBody.build(V, F)
        P = np.zeros((2, 4, 3))
        P[0] = [[-0.15, 0, 0.9], [0.15, 0, 0.9], [0.15, 0.5, 0.9], [-0.15, 0.5, 0.9]]
        P[1] = [[-0.15, 0, 0.5], [0.15, 0, 0.5], [0.15, 0.5, 0.5], [-0.15, 0.5, 0.5]]
        v, h = edge_lengths(P)
        rv, rh = 10 * v, 10 * h  # everything slack ...
        rh[1, 0] = 0.05  # ... but the edge across the limb
        fixed = np.ones((2, 4), bool)
        fixed[1, 1] = False
        sd = body.signed_distance(P.reshape(-1, 3)).reshape(2, 4)
        Q, _ = reconstrain(P, ~fixed, rv, rh, MAX_STRETCH, 50, collider=body, margin=0.002, distance=sd)
        assert Q[1, 1, 0] > 0.08  # still on its own side, against the limb
        assert capped_cylinder_sd(Q[1, 1][None], [0.0, 0, 0], [0.0, 0, 1.0], 0.08)[0] > 0.0
        # without the per-sweep limit the first projection jumps through the cylinder
        T, _ = reconstrain(P, ~fixed, rv, rh, MAX_STRETCH, 50, collider=body, margin=0.002, distance=sd,
                           max_move=1.0)
        assert T[1, 1, 0] < 0.0

    def test_bad_shapes(self) -> None:
        g, fixed, P = _stretched()
        with pytest.raises(ValueError, match="rest lengths"):
            reconstrain(P, ~fixed, g.rest_vertical[1:], g.rest_horizontal)
        with pytest.raises(ValueError, match="target"):
            reconstrain(P, ~fixed, g.rest_vertical, g.rest_horizontal, 1.1, target=1.2)
        with pytest.raises(ValueError, match="relaxation"):
            reconstrain(P, ~fixed, g.rest_vertical, g.rest_horizontal, 1.1, relaxation=2.0)
        with pytest.raises(ValueError, match="stall_weights"):
            reconstrain(P, ~fixed, g.rest_vertical, g.rest_horizontal, 1.1, stall_weights=np.ones((2, 2)))


class TestContactsTooFar:
    def _grid(self):
        g = skirt_from_measures(0.8, 1.4, 0.6, 6, 12)
        fixed = np.zeros((6, 12), bool)
        fixed[0] = True
        return g, fixed, g.local.copy()

    def test_ring_chain(self) -> None:
        g, fixed, P = self._grid()
        fixed[3, [2, 5]] = True  # two free particles between them, 3 rest lengths of ring
        rv, rh = g.rest_vertical, g.rest_horizontal
        assert not contacts_too_far(P, fixed, rv, rh, MAX_STRETCH)  # at rest: the chord is shorter
        d = P[3, 5] - P[3, 2]
        chain = rh[3, 2:5].sum()
        P[3, 5] = P[3, 2] + d / np.linalg.norm(d) * 1.09 * chain
        assert not contacts_too_far(P, fixed, rv, rh, MAX_STRETCH)
        P[3, 5] = P[3, 2] + d / np.linalg.norm(d) * 1.11 * chain
        assert contacts_too_far(P, fixed, rv, rh, MAX_STRETCH)

    def test_ring_chain_across_the_seam(self) -> None:
        g, fixed, P = self._grid()
        fixed[2, [11, 1]] = True  # neighbours of column 0 across the wrap-around
        rv, rh = g.rest_vertical, g.rest_horizontal
        d = P[2, 1] - P[2, 11]
        P[2, 1] = P[2, 11] + d / np.linalg.norm(d) * 1.2 * (rh[2, 11] + rh[2, 0])
        assert contacts_too_far(P, fixed, rv, rh, MAX_STRETCH)

    def test_column_chain(self) -> None:
        g, fixed, P = self._grid()
        fixed[4, 3] = True  # rings 1-3 of column 3 free between the waistband and ring 4
        rv, rh = g.rest_vertical, g.rest_horizontal
        assert not contacts_too_far(P, fixed, rv, rh, MAX_STRETCH)
        P[4, 3] = P[0, 3] + 1.2 * (P[4, 3] - P[0, 3])
        assert contacts_too_far(P, fixed, rv, rh, MAX_STRETCH)

    def test_adjacent_contacts_are_not_a_free_chain(self) -> None:
        g, fixed, P = self._grid()
        fixed[:, 3] = True  # a whole column on the body ...
        fixed[3, 2] = True
        P[:, 3] += 2.0 * (P[3, 3] - P[3, 2])  # ... moved: edge (3, 2)-(3, 3) between two contacts at 3 x rest
        assert not contacts_too_far(P, fixed, g.rest_vertical, g.rest_horizontal, MAX_STRETCH)
        assert np.linalg.norm(P[3, 3] - P[3, 2]) > 2.9 * g.rest_horizontal[3, 2]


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
