"""core/cloth/wind.py: the wind model (paper §3, Fig. 9).

Frame convention pinned here: the pelvis frame's forward axis is -Y (Blender: the subject faces
-Y), a wind direction is where the wind blows *towards*, given in the pelvis frame.  A frontal
wind (from the front onto the subject) is +Y and carries the hem backwards (+Y local).
"""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.cloth.drape import DrapeState
from drapecap.core.cloth.frame import FORWARD_LOCAL, transform_points
from drapecap.core.cloth.params import DrapeParams
from drapecap.core.cloth.skirt import drape_skirt
from drapecap.core.cloth.wind import Wind, apply_wind

FRONTAL = -FORWARD_LOCAL  # blowing from the front towards the back
BACKWARD = FORWARD_LOCAL  # blowing from behind towards the front


def _hem_local(r, legs) -> np.ndarray:
    return transform_points(np.linalg.inv(legs.pelvis), r.positions[-1])


class TestWindDirection:
    @pytest.mark.parametrize("pose", ["standing", "legs_apart"])
    def test_frontal_wind_moves_hem_back_and_backward_wind_forward(self, skirt, legs_in_pose, pose) -> None:
        legs = legs_in_pose(pose, yaw_deg=30.0)  # turned subject: the wind follows the pelvis frame
        still = _hem_local(drape_skirt(skirt, legs.pelvis, legs.body), legs)
        front = _hem_local(drape_skirt(skirt, legs.pelvis, legs.body, wind=Wind(FRONTAL, 15.0)), legs)
        back = _hem_local(drape_skirt(skirt, legs.pelvis, legs.body, wind=Wind(BACKWARD, 15.0)), legs)
        assert front[:, 1].mean() > still[:, 1].mean() + 0.05  # backwards = +Y local
        assert back[:, 1].mean() < still[:, 1].mean() - 0.05
        # the columns behind the legs swing freely: by the full angle about the waistband
        rear = slice(20, 29)  # columns around the back (column 24 = +Y)
        assert np.all(front[rear, 2] > still[rear, 2])  # rotated up and back

    def test_wind_stops_at_the_body(self, skirt, legs_in_pose) -> None:
        legs = legs_in_pose("standing", yaw_deg=30.0)
        r = drape_skirt(skirt, legs.pelvis, legs.body, wind=Wind(FRONTAL, 40.0))
        assert r.wind_stopped > 0  # front columns are blocked by the legs
        assert legs.exact_sd(r.positions[1:]).min() >= -1e-3

    def test_exact_angle_for_a_free_column(self) -> None:
        class Far:
            def signed_distance(self, points, upper_bound=None):
                return np.full(len(points), 1.0)

        P = np.zeros((5, 3, 3))
        P[:, :, 2] = -0.1 * np.arange(5)[:, None]
        P[:, :, 0] = np.arange(3)[None, :]
        fixed = np.zeros((5, 3), bool)
        fixed[0] = True
        state = DrapeState(P.copy(), fixed, fixed.copy(), np.ones((5, 3)))
        apply_wind(state, Far(), np.array([0.0, 1.0, 0.0]), 15.0, DrapeParams())
        # every hanging column swings downwind (+Y) by exactly 15 degrees about its top particle
        ang = np.arctan2(state.P[-1, :, 1], -state.P[-1, :, 2])
        np.testing.assert_allclose(ang, np.deg2rad(15.0), atol=1e-12)
        np.testing.assert_allclose(np.linalg.norm(state.P[-1] - state.P[0], axis=1), 0.4, atol=1e-12)


class TestWindValidation:
    def test_rejects_vertical_wind(self) -> None:
        with pytest.raises(ValueError, match="no horizontal component"):
            Wind(np.array([0.0, 0.0, 1.0]), 10.0).world_direction(np.eye(3), np.array([0, 0, 1.0]))

    def test_rejects_non_finite_force(self) -> None:
        state = DrapeState(np.zeros((2, 3, 3)), np.ones((2, 3), bool), np.ones((2, 3), bool), np.ones((2, 3)))
        with pytest.raises(ValueError, match="force"):
            apply_wind(state, None, np.array([1.0, 0, 0]), np.nan, DrapeParams())
