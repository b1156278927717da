"""tests/core/kinematics/synthetic_chain.py: the synthetic lower body the tests use."""

from __future__ import annotations

import numpy as np

from .synthetic_chain import lower_body, segment_points



class TestLowerBody:
    def test_joint_names_and_dofs(self):
        chain, segments = lower_body()
        assert chain.names == ["pelvis", "thigh.L", "shin.L", "foot.L", "thigh.R", "shin.R", "foot.R"]
        assert chain.n_dofs == 12
        assert set(segments) == set(chain.names)
        np.testing.assert_allclose(chain.rest_positions[chain.joint_index("shin.R")], [-0.1, 0, 0.5])


class TestSegmentPoints:
    def test_points_on_capsules_and_weights_normalised(self):
        chain, segments = lower_body(sides=("L",))
        V, W = segment_points(chain, segments, per_segment=50, seed=0, blend_length=0.1)
        assert V.shape == (200, 3) and W.shape == (200, chain.n_joints)
        np.testing.assert_allclose(W.sum(axis=1), 1.0)
        a, b, r = segments["shin.L"]
        k = list(segments).index("shin.L")
        shin = V[50 * k:50 * (k + 1)]
        u = (b - a) / np.linalg.norm(b - a)
        rel = shin - a
        radial = rel - (rel @ u)[:, None] * u
        np.testing.assert_allclose(np.linalg.norm(radial, axis=1), r, atol=1e-12)
        assert np.any((W[50 * k:50 * (k + 1), chain.joint_index("thigh.L")] > 0))  # blended near the knee
