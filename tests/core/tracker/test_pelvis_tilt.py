"""core/tracker/pelvis_tilt.py: the pelvis tilt that leaves the legs in place."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.kinematics.synthetic import lower_body
from drapecap.core.kinematics.twist import log_so3
from drapecap.core.tracker.pelvis_tilt import tilt_dofs, tilted


@pytest.fixture
def chain():
    return lower_body()[0]


def walking_pose(chain) -> np.ndarray:
    rng = np.random.default_rng(3)
    x = chain.rest_pose()
    x[:3], x[3:6] = [0.1, -0.2, 0.7], [0.3, -0.1, 0.05]
    lo, hi = chain.limits.T
    x[6:] = lo + (hi - lo) * rng.uniform(0.3, 0.7, len(lo))
    return x


class TestTiltDofs:
    def test_finds_both_hips_flexion_about_the_lateral_axis(self, chain):
        axis, idx, signs = tilt_dofs(chain)
        assert abs(abs(axis[0]) - 1.0) < 1e-12  # the synthetic chain's medio-lateral axis is world X
        names = [chain.layout.names[i] for i in idx]
        assert sorted(n.split(":")[0] for n in names) == sorted(j.name for j in chain.joints
                                                                 if j.parent == chain.names[0])
        assert all(s in (-1.0, 1.0) for s in signs)


class TestTilted:
    @pytest.mark.parametrize("degrees", [-15.0, 4.0, 25.0])
    def test_legs_stay_and_the_pelvis_turns_by_the_angle(self, chain, degrees):
        x = walking_pose(chain)
        y = tilted(chain, x, degrees)
        a, b = chain.forward(x), chain.forward(y)
        root = chain.names[0]
        for i, name in enumerate(chain.names):
            if name == root:
                continue
            np.testing.assert_allclose(b.joint_transforms[i], a.joint_transforms[i], atol=1e-9, err_msg=name)
        turn = log_so3(b.root[:3, :3] @ a.root[:3, :3].T)
        assert np.rad2deg(np.linalg.norm(turn)) == pytest.approx(abs(degrees), abs=1e-9)
        lateral = a.root[:3, :3] @ tilt_dofs(chain)[0]
        assert abs(np.dot(turn / np.linalg.norm(turn), lateral)) == pytest.approx(1.0, abs=1e-12)

    def test_zero_is_the_same_pose(self, chain):
        x = walking_pose(chain)
        np.testing.assert_allclose(tilted(chain, x, 0.0), x, atol=1e-12)
