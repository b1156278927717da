"""core/cloth/skirt.py: draping a skirt on a posed legs body (paper §3, Figs. 7-8)."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.cloth.collision import CollisionBody
from drapecap.core.cloth.frame import transform_points
from drapecap.core.cloth.grid import edge_lengths
from drapecap.core.cloth.params import DrapeParams
from drapecap.core.cloth.primitives import capped_cylinder_sd, legs_body
from drapecap.core.cloth.skirt import drape_skirt
from drapecap.core.cloth.wind import Wind

TOLERANCE = 1e-3  # metres: how far inside the exact solid a particle may be reported


class TestDrapeSkirt:
    def test_no_particle_inside_the_body(self, skirt, posed_legs) -> None:
        name, legs = posed_legs
        r = drape_skirt(skirt, legs.pelvis, legs.body)
        sd = legs.exact_sd(r.positions[1:])  # ring 0 is the waistband, pinned to the pelvis
        assert sd.min() >= -TOLERANCE, f"{name}: a particle {-sd.min():.4f} m inside the legs"
        assert r.min_signed_distance >= DrapeParams().margin - TOLERANCE

    def test_waistband_stays_on_the_pelvis(self, skirt, posed_legs) -> None:
        _, legs = posed_legs
        r = drape_skirt(skirt, legs.pelvis, legs.body)
        np.testing.assert_array_equal(r.positions[0], skirt.place(legs.pelvis)[0])
        assert r.fixed[0].all()

    def test_waistband_inside_the_body_stays_on_the_pelvis(self, skirt, legs_in_pose) -> None:
        legs = legs_in_pose("left_leg_raised_60")
        low = legs.pelvis.copy()
        low[2, 3] -= 0.1  # the waistband 3 cm inside the thighs' tops
        placed = skirt.place(low)
        assert legs.exact_sd(placed[0]).min() < -0.02
        r = drape_skirt(skirt, low, legs.body)
        np.testing.assert_array_equal(r.positions[0], placed[0])

    def test_shapes_and_triangulation(self, skirt, posed_legs) -> None:
        _, legs = posed_legs
        r = drape_skirt(skirt, legs.pelvis, legs.body)
        assert r.positions.shape == (20, 48, 3) and r.fixed.shape == (20, 48)
        assert r.faces.shape == (2 * 19 * 48, 3) and r.faces.max() == 20 * 48 - 1
        assert 0 < r.iterations <= 50
        # every particle hangs from a fixed particle of its own column (rings above it)
        piv = r.pivot
        assert r.fixed.reshape(-1)[piv.reshape(-1)].all()
        np.testing.assert_array_equal(piv % 48, np.broadcast_to(np.arange(48), (20, 48)))
        assert np.all(piv // 48 <= np.arange(20)[:, None])

    def test_standing_skirt_hangs_straight(self, skirt, legs_in_pose) -> None:
        legs = legs_in_pose("standing")
        r = drape_skirt(skirt, legs.pelvis, legs.body)
        # waist 1.3 m (radius 0.207 m) clears legs reaching 0.18 m: the flared skirt swings in
        # to hang vertically below the waistband, ring distances unchanged
        np.testing.assert_allclose(r.positions[:, :, :2], np.broadcast_to(r.positions[0, :, :2], (20, 48, 2)),
                                   atol=1e-9)
        v, _ = edge_lengths(r.positions)
        np.testing.assert_allclose(v, skirt.rest_vertical, atol=1e-9)
        assert r.fixed[1:].sum() == 0

    def test_raised_leg_lifts_the_front(self, skirt, legs_in_pose) -> None:
        legs = legs_in_pose("left_leg_raised_60")
        r = drape_skirt(skirt, legs.pelvis, legs.body)
        local = transform_points(np.linalg.inv(legs.pelvis), r.positions)
        front_left = local[-1, 1:6]  # hem columns in front of the raised left leg
        back = local[-1, 22:27]
        assert front_left[:, 2].mean() > back[:, 2].mean() + 0.1  # hem raised by the thigh
        assert front_left[:, 1].mean() < -0.3  # and carried forward
        assert r.lifted_columns > 0


def _free_edge_ratios(r, skirt) -> np.ndarray:
    """Length / rest of every edge of a draped skirt with at least one free end."""
    v, h = edge_lengths(r.positions)
    free = ~r.fixed
    fv = free[1:] | free[:-1]
    fh = free | np.roll(free, -1, axis=1)
    return np.concatenate([(v / skirt.rest_vertical)[fv], (h / skirt.rest_horizontal)[fh]])


class TestReconstrainInDrape:
    @pytest.mark.parametrize("wind", [None, Wind(np.array([0, 1.0, 0]), 15.0)], ids=["still", "frontal wind"])
    def test_legs_apart_no_free_edge_beyond_threshold(self, skirt, legs_in_pose, wind) -> None:
        # the spread legs leave contacts farther apart than the free cloth between them allows:
        # the contacts slide over the skin until every free edge meets the threshold
        legs = legs_in_pose("legs_apart")
        params = DrapeParams()
        r = drape_skirt(skirt, legs.pelvis, legs.body, params, wind)
        assert r.reconstrain_sweeps <= params.reconstrain_iterations
        assert r.stretch_before > 2.0
        ratios = _free_edge_ratios(r, skirt)
        assert ratios.size > 0 and ratios.max() <= params.max_stretch + 1e-9
        assert r.max_stretch == pytest.approx(ratios.max())
        assert legs.exact_sd(r.positions[1:]).min() >= -TOLERANCE

    def test_slid_contacts_off_the_skin_are_free(self, skirt, legs_in_pose) -> None:
        legs = legs_in_pose("legs_apart")
        params = DrapeParams()
        r = drape_skirt(skirt, legs.pelvis, legs.body, params, Wind(np.array([0, 1.0, 0]), 15.0))
        contact = r.fixed.copy()
        contact[0] = False
        assert contact.any()
        # every particle still marked fixed touches the legs (up to the collision body's error
        # at the cap rims); free ones hang from a fixed particle above them
        assert legs.exact_sd(r.positions[contact]).max() <= params.threshold + 2e-3
        assert r.fixed.reshape(-1)[r.pivot.reshape(-1)].all()

    def test_without_sliding_the_paper_leaves_the_contacts(self, skirt, legs_in_pose) -> None:
        legs = legs_in_pose("legs_apart")
        held = drape_skirt(skirt, legs.pelvis, legs.body, DrapeParams(contact_slide=0.0))
        slid = drape_skirt(skirt, legs.pelvis, legs.body)
        assert held.max_stretch > 1.5  # the paper's free-particles-only reconstraining: infeasible here
        assert slid.max_stretch <= 1.1 + 1e-9
        assert not (slid.fixed & ~held.fixed).any()  # sliding only releases contacts

    def test_wind_stretch_is_reconstrained_below_threshold(self, skirt, standing_yawed) -> None:
        legs = standing_yawed
        params = DrapeParams(max_stretch=1.1)
        r = drape_skirt(skirt, legs.pelvis, legs.body, params, Wind(np.array([0, 1.0, 0]), 20.0))
        assert r.stretch_before > 2.0  # the wind swings free columns away from blocked ones
        assert r.max_stretch <= 1.1 + 1e-9


class TestWarmStart:
    def test_redrape_after_a_small_pose_change(self, skirt) -> None:
        T = np.eye(4)
        T[2, 3] = 0.9
        VA, F, _, _ = legs_body(hip_flexion_deg=(60.0, 0.0))
        VB, _, _, axes = legs_body(hip_flexion_deg=(62.0, 0.0))
        previous = drape_skirt(skirt, T, CollisionBody.build(VA, F))
        body = CollisionBody.build(VB, F)
        cold = drape_skirt(skirt, T, body)
        warm = drape_skirt(skirt, T, body, start=previous.draped_local)
        assert warm.iterations < cold.iterations
        gap = np.linalg.norm(warm.positions - cold.positions, axis=-1)
        assert gap.mean() < 0.005  # same drape within a few mm on average
        sd = np.minimum(*(capped_cylinder_sd(warm.positions[1:].reshape(-1, 3), a[0], a[1], 0.08) for a in axes))
        assert sd.min() >= -TOLERANCE

    def test_start_shape_is_checked(self, skirt, legs_in_pose) -> None:
        legs = legs_in_pose("standing")
        with pytest.raises(ValueError, match="skirt: start must be"):
            drape_skirt(skirt, legs.pelvis, legs.body, start=np.zeros((3, 3, 3)))


class TestRingCoupling:
    """DrapeParams.ring_coupling_every: reconstraining sweeps between the kinematic iterations."""

    def test_off_by_default(self) -> None:
        assert DrapeParams().ring_coupling_every == 0

    def test_raised_thigh_pulls_the_neighbouring_columns_in(self, skirt, legs_in_pose) -> None:
        # kinematic draping leaves the columns beside the raised thigh hanging, the hem's ring 13.9x its rest
        # length before the final reconstraining (2.44 after it); sweeps every 5 iterations: 5.98 / 1.86
        legs = legs_in_pose("left_leg_raised_60")
        paper = drape_skirt(skirt, legs.pelvis, legs.body)
        coupled = drape_skirt(skirt, legs.pelvis, legs.body, DrapeParams(ring_coupling_every=5))
        assert paper.stretch_before > 12.0 and coupled.stretch_before < 7.0
        assert coupled.max_stretch < paper.max_stretch - 0.3
        assert legs.exact_sd(coupled.positions[1:]).min() > 0.0  # nothing inside the legs
        np.testing.assert_array_equal(coupled.positions[0], paper.positions[0])  # waistband on the pelvis

    def test_standing_skirt_is_unchanged(self, skirt, legs_in_pose) -> None:
        legs = legs_in_pose("standing")
        paper = drape_skirt(skirt, legs.pelvis, legs.body)
        coupled = drape_skirt(skirt, legs.pelvis, legs.body, DrapeParams(ring_coupling_every=5))
        # the sweeps after iteration 5 find no stretched edge: the same draping
        assert coupled.iterations == paper.iterations == 5
        np.testing.assert_array_equal(coupled.positions, paper.positions)

    def test_negative_counts_are_rejected(self) -> None:
        with pytest.raises(ValueError, match="iteration counts"):
            DrapeParams(ring_coupling_every=-1)
        with pytest.raises(ValueError, match="iteration counts"):
            DrapeParams(ring_coupling_sweeps=-2)
