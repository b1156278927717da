"""Linear blend skinning, its analytic pose Jacobian, and vertex subsampling."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse

from drapecap.core.kinematics.chain import KinematicsError
from drapecap.core.kinematics.skinning import Skin

from .synthetic_chain import lower_body, segment_points


@pytest.fixture(scope="module")
def body():
    chain, segments = lower_body()
    V, W = segment_points(chain, segments, per_segment=40, seed=1, blend_length=0.08)
    return chain, Skin(chain, V, W, name="legs")


def random_pose(chain, rng) -> np.ndarray:
    return np.concatenate([rng.normal(scale=0.4, size=6), rng.normal(scale=0.5, size=chain.n_dofs)])


class TestSkin:
    def test_single_index_moves_rigidly(self, body):
        chain, _ = body
        V = np.array([[0.1, 0.05, 0.3], [0.0, 0.0, 1.0]])
        skin = Skin(chain, V, np.array([chain.joint_index("shin.L"), 0]))
        x = chain.rest_pose()
        x[chain.layout.index("shin.L:0")] = np.pi / 2
        X = skin.pose_points(chain.forward(x))
        # knee at (0.1, 0, 0.5): offset (0, 0.05, -0.2) turned +90 deg about x -> (0, 0.2, 0.05)
        np.testing.assert_allclose(X, [[0.1, 0.2, 0.55], [0.0, 0.0, 1.0]], atol=1e-15)

    def test_blend_is_weighted_average(self, body):
        chain, _ = body
        V = np.array([[0.1, 0.0, 0.5]])
        W = np.zeros((1, chain.n_joints))
        W[0, chain.joint_index("thigh.L")] = 3.0  # rows are normalised: 0.75 / 0.25
        W[0, 0] = 1.0
        skin = Skin(chain, V, W)
        x = chain.rest_pose()
        x[chain.layout.index("thigh.L:0")] = 0.5
        fk = chain.forward(x)
        G_t, G_p = fk.joint_transforms[chain.joint_index("thigh.L")], fk.joint_transforms[0]
        expected = 0.75 * (G_t[:3, :3] @ V[0] + G_t[:3, 3]) + 0.25 * (G_p[:3, :3] @ V[0] + G_p[:3, 3])
        np.testing.assert_allclose(skin.pose_points(fk)[0], expected, atol=1e-15)

    def test_blended_transforms_equal_blended_points(self, body):
        """pose_points blends the transforms, jacobian the transformed points: the same points to rounding."""
        chain, skin = body
        fk = chain.forward(random_pose(chain, np.random.default_rng(3)))
        X, _ = skin.jacobian(fk)
        np.testing.assert_allclose(skin.pose_points(fk), X, rtol=0, atol=1e-14)
        idx = np.array([5, 0, 17, 5])
        np.testing.assert_allclose(skin.pose_points(fk, idx), X[idx], rtol=0, atol=1e-14)

    def test_sparse_weights_equal_dense(self, body):
        chain, skin = body
        W = np.zeros((skin.n_vertices, chain.n_joints))
        np.put_along_axis(W, skin.influence_joints, skin.influence_weights, axis=1)
        sp = Skin(chain, skin.rest_vertices, scipy.sparse.csr_matrix(W))
        fk = chain.forward(random_pose(chain, np.random.default_rng(0)))
        np.testing.assert_allclose(sp.pose_points(fk), skin.pose_points(fk), atol=1e-15)

    def test_errors_name_the_skin(self, body):
        chain, _ = body
        V = np.zeros((2, 3))
        with pytest.raises(KinematicsError, match="skirt: weights must be"):
            Skin(chain, V, np.ones((2, 3)), name="skirt")
        with pytest.raises(KinematicsError, match="skirt: joint index out of range"):
            Skin(chain, V, np.array([0, 99]), name="skirt")
        with pytest.raises(KinematicsError, match=r"skirt: vertices \[1\] have no weight"):
            W = np.zeros((2, chain.n_joints))
            W[0, 0] = 1
            Skin(chain, V, W, name="skirt")
        with pytest.raises(KinematicsError, match="skirt: weights must be finite and non-negative"):
            Skin(chain, V, -np.ones((2, chain.n_joints)), name="skirt")
        with pytest.raises(KinematicsError, match="skirt: rest vertices"):
            Skin(chain, np.zeros((2, 2)), np.array([0, 0]), name="skirt")
        with pytest.raises(KinematicsError, match="skirt: vertex indices"):
            Skin(chain, V, np.array([0, 0]), name="skirt").pose_points(chain.forward(chain.rest_pose()), [2])


class TestSubset:
    def test_subset_poses_the_same(self, body):
        chain, skin = body
        idx = np.array([5, 0, 77])
        fk = chain.forward(random_pose(chain, np.random.default_rng(1)))
        np.testing.assert_array_equal(skin.subset(idx).pose_points(fk), skin.pose_points(fk, idx))


class TestFromPosedPoints:
    def test_roundtrip_and_rigid_follow(self, body):
        chain, _ = body
        rng = np.random.default_rng(8)
        fk1 = chain.forward(random_pose(chain, rng))
        fk2 = chain.forward(random_pose(chain, rng))
        X = rng.normal(scale=0.3, size=(10, 3)) + [0, 0, 0.5]
        joints = rng.integers(0, chain.n_joints, 10)
        skin = Skin.from_posed_points(chain, fk1, X, joints, name="skirt")
        np.testing.assert_allclose(skin.pose_points(fk1), X, atol=1e-14)
        G = fk2.joint_transforms[joints] @ np.linalg.inv(fk1.joint_transforms[joints])
        expected = np.einsum("nab,nb->na", G[:, :3, :3], X) + G[:, :3, 3]
        np.testing.assert_allclose(skin.pose_points(fk2), expected, atol=1e-14)

    def test_blended_roundtrip(self, body):
        chain, skin = body
        fk = chain.forward(random_pose(chain, np.random.default_rng(9)))
        W = np.zeros((skin.n_vertices, chain.n_joints))
        np.put_along_axis(W, skin.influence_joints, skin.influence_weights, axis=1)
        X = skin.pose_points(fk)
        again = Skin.from_posed_points(chain, fk, X, W)
        np.testing.assert_allclose(again.rest_vertices, skin.rest_vertices, atol=1e-13)


class TestConcatenate:
    def test_indices_follow_in_order(self, body):
        chain, skin = body
        extra = Skin(chain, np.array([[0.0, 0.0, 1.2], [0.1, 0.1, 0.2]]), np.array([0, 3]), name="skirt")
        both = Skin.concatenate([skin, extra])
        fk = chain.forward(random_pose(chain, np.random.default_rng(10)))
        np.testing.assert_array_equal(both.pose_points(fk), np.concatenate([skin.pose_points(fk), extra.pose_points(fk)]))
        _, J = both.jacobian(fk, [skin.n_vertices + 1])
        np.testing.assert_allclose(J, extra.jacobian(fk, [1])[1], atol=1e-15)

    def test_other_chain_rejected(self, body):
        chain, skin = body
        other, _ = lower_body(sides=("L",))
        with pytest.raises(KinematicsError, match="skin 'x' is bound to a different chain"):
            Skin.concatenate([skin, Skin(other, np.zeros((1, 3)), np.array([0]), name="x")])


class TestJacobian:
    def test_matches_central_differences(self, body):
        chain, skin = body
        rng = np.random.default_rng(5)
        eps = 1e-6
        for _ in range(3):
            x = random_pose(chain, rng)
            X, J = skin.jacobian(chain.forward(x))
            np.testing.assert_allclose(X, skin.pose_points(chain.forward(x)), atol=1e-15)
            num = np.zeros_like(J)
            for k in range(chain.layout.size):
                d = np.zeros(chain.layout.size)
                d[k] = eps
                Xp = skin.pose_points(chain.forward(chain.retract(x, d)))
                Xm = skin.pose_points(chain.forward(chain.retract(x, -d)))
                num[:, :, k] = (Xp - Xm) / (2 * eps)
            np.testing.assert_allclose(J, num, atol=1e-6, rtol=0)
            assert np.max(np.abs(J - num)) < 1e-8  # report-level: central differences agree far below 1e-6

    def test_root_columns(self, body):
        chain, skin = body
        fk = chain.forward(random_pose(chain, np.random.default_rng(2)))
        X, J = skin.jacobian(fk, [3])
        np.testing.assert_array_equal(J[0, :, 3:6], np.eye(3))
        np.testing.assert_allclose(J[0, :, 2], np.cross([0, 0, 1.0], X[0] - fk.pivot), atol=1e-15)

    def test_unaffected_dofs_are_zero(self, body):
        chain, _ = body
        skin = Skin(chain, np.array([[0.1, 0.0, 0.7]]), np.array([chain.joint_index("thigh.L")]))
        _, J = skin.jacobian(chain.forward(random_pose(chain, np.random.default_rng(3))))
        moved = [chain.layout.index(f"thigh.L:{k}") for k in range(3)]
        others = [k for k in range(6, chain.layout.size) if k not in moved]
        np.testing.assert_array_equal(J[0][:, others], 0.0)
        assert np.all(np.linalg.norm(J[0][:, moved], axis=0) > 0)
