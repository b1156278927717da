"""core/cloth/frame.py: frame conventions (pelvis +Z up, facing -Y, column 0 in front)."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.cloth.frame import (FORWARD_LOCAL, LEFT_LOCAL, check_transform, column_directions, horizontal,
                                     invert_transform)
from drapecap.core.kinematics.twist import exp_so3


class TestColumnDirections:
    def test_front_left_back_right(self) -> None:
        d = column_directions(8)
        np.testing.assert_allclose(d[0], FORWARD_LOCAL, atol=1e-12)
        np.testing.assert_allclose(d[2], LEFT_LOCAL, atol=1e-12)
        np.testing.assert_allclose(d[4], -FORWARD_LOCAL, atol=1e-12)
        np.testing.assert_allclose(d[6], -LEFT_LOCAL, atol=1e-12)
        # counter-clockwise about +Z seen from above
        assert np.cross(d[0], d[1])[2] > 0


class TestCheckTransform:
    def test_rejects_bad_matrices(self) -> None:
        with pytest.raises(ValueError, match="pelvis: expected a finite"):
            check_transform(np.eye(3), "pelvis")
        with pytest.raises(ValueError, match="pelvis: the 3x3 part is not a rotation"):
            check_transform(np.diag([1.0, 1.0, -1.0, 1.0]), "pelvis")
        np.testing.assert_array_equal(check_transform(np.eye(4), "pelvis"), np.eye(4))


class TestHorizontal:
    def test_removes_the_up_component(self) -> None:
        np.testing.assert_allclose(horizontal(np.array([[1.0, 2.0, 3.0]])), [[1.0, 2.0, 0.0]])


class TestInvertTransform:
    def test_round_trip(self) -> None:
        T = np.eye(4)
        T[:3, :3] = exp_so3([0.3, -0.2, 1.1])
        T[:3, 3] = [0.5, -1.0, 2.0]
        np.testing.assert_allclose(invert_transform(T) @ T, np.eye(4), atol=1e-12)
