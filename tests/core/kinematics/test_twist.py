"""Twist algebra: hat/vee, exp/log maps, rotation twists (paper eqs. 1-5)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from drapecap.core.kinematics.twist import (exp_se3, exp_so3, hat_se3, hat_so3, log_se3, log_so3,
                                            rotation_twist, so3_left_jacobian, vee_se3, vee_so3)

RNG = np.random.default_rng(42)


def random_twists(n: int, max_angle: float = 3.0) -> np.ndarray:
    w = RNG.normal(size=(n, 3))
    w *= (RNG.uniform(0, max_angle, n) / np.linalg.norm(w, axis=1))[:, None]
    return np.concatenate([w, RNG.normal(size=(n, 3))], axis=1)


class TestHatSo3:
    def test_matches_paper_eq3_layout(self):
        W = hat_so3([1.0, 2.0, 3.0])
        np.testing.assert_array_equal(W, [[0, -3, 2], [3, 0, -1], [-2, 1, 0]])

    def test_is_cross_product_vectorised(self):
        w, x = RNG.normal(size=(5, 3)), RNG.normal(size=(5, 3))
        np.testing.assert_allclose(np.einsum("nij,nj->ni", hat_so3(w), x), np.cross(w, x), atol=1e-15)

    def test_rejects_wrong_shape(self):
        with pytest.raises(ValueError, match="hat_so3"):
            hat_so3([1.0, 2.0])


class TestVeeSo3:
    def test_inverts_hat(self):
        w = RNG.normal(size=(4, 2, 3))
        np.testing.assert_array_equal(vee_so3(hat_so3(w)), w)


class TestHatSe3:
    def test_matches_paper_eq5_layout(self):
        X = hat_se3([1, 2, 3, 4, 5, 6])
        np.testing.assert_array_equal(X, [[0, -3, 2, 4], [3, 0, -1, 5], [-2, 1, 0, 6], [0, 0, 0, 0]])


class TestVeeSe3:
    def test_inverts_hat(self):
        xi = RNG.normal(size=(7, 6))
        np.testing.assert_array_equal(vee_se3(hat_se3(xi)), xi)


class TestExpSo3:
    def test_matches_expm(self):
        for w in random_twists(20)[:, :3]:
            np.testing.assert_allclose(exp_so3(w), scipy.linalg.expm(hat_so3(w)), atol=1e-12)

    def test_small_angles_accurate(self):
        for angle in (0.0, 1e-9, 1e-5, 0.009, 0.011):
            w = angle * np.array([0.6, 0.0, 0.8])
            np.testing.assert_allclose(exp_so3(w), scipy.linalg.expm(hat_so3(w)), atol=1e-15)

    def test_quarter_turn_about_z(self):
        np.testing.assert_allclose(exp_so3([0, 0, np.pi / 2]) @ [1.0, 0, 0], [0, 1, 0], atol=1e-15)


class TestExpSe3:
    def test_matches_expm_random(self):
        xis = random_twists(50)
        M = exp_se3(xis)
        for xi, Mi in zip(xis, M):
            np.testing.assert_allclose(Mi, scipy.linalg.expm(hat_se3(xi)), atol=1e-12)

    def test_small_rotation_matches_expm(self):
        for angle in (0.0, 1e-8, 1e-4, 0.0099, 0.0101):
            xi = np.concatenate([angle * np.array([0.0, 0.6, 0.8]), [0.3, -1.0, 2.0]])
            np.testing.assert_allclose(exp_se3(xi), scipy.linalg.expm(hat_se3(xi)), atol=1e-14)

    def test_pure_translation(self):
        M = exp_se3([0, 0, 0, 1.0, 2.0, 3.0])
        np.testing.assert_array_equal(M, [[1, 0, 0, 1], [0, 1, 0, 2], [0, 0, 1, 3], [0, 0, 0, 1]])

    def test_translation_is_left_jacobian_times_v(self):
        xi = random_twists(1)[0]
        np.testing.assert_allclose(exp_se3(xi)[:3, 3], so3_left_jacobian(xi[:3]) @ xi[3:], atol=1e-14)


class TestLogSo3:
    def test_inverts_exp(self):
        w = random_twists(50, max_angle=np.pi - 1e-6)[:, :3]
        np.testing.assert_allclose(log_so3(exp_so3(w)), w, atol=1e-10)

    def test_near_pi(self):
        for angle in (np.pi - 0.02, np.pi - 1e-3, np.pi - 1e-7):
            w = angle * np.array([2.0, -1.0, 2.0]) / 3
            np.testing.assert_allclose(log_so3(exp_so3(w)), w, atol=1e-9)

    def test_exactly_pi_gives_equivalent_rotation(self):
        R = np.diag([1.0, -1.0, -1.0])  # 180 deg about x
        w = log_so3(R)
        assert np.linalg.norm(w) == pytest.approx(np.pi, abs=1e-12)
        np.testing.assert_allclose(exp_so3(w), R, atol=1e-12)

    def test_identity(self):
        np.testing.assert_array_equal(log_so3(np.eye(3)), [0, 0, 0])


class TestLogSe3:
    def test_log_exp_roundtrip(self):
        xis = random_twists(50, max_angle=np.pi - 1e-3)
        np.testing.assert_allclose(log_se3(exp_se3(xis)), xis, atol=1e-10)

    def test_exp_log_roundtrip(self):
        M = exp_se3(random_twists(10, max_angle=6.0))  # angles beyond pi wrap, motions agree
        np.testing.assert_allclose(exp_se3(log_se3(M)), M, atol=1e-10)


class TestSo3LeftJacobian:
    def test_is_derivative_of_log(self):
        phi = np.array([0.4, -1.1, 0.7])
        R = exp_so3(phi)
        eps = 1e-6
        num = np.stack([(log_so3(exp_so3(eps * e) @ R) - log_so3(exp_so3(-eps * e) @ R)) / (2 * eps)
                        for e in np.eye(3)], axis=1)
        np.testing.assert_allclose(num, np.linalg.inv(so3_left_jacobian(phi)), atol=1e-8)


class TestRotationTwist:
    def test_quarter_turn_about_z_through_1_0_0(self):
        xi = rotation_twist([0, 0, 1.0], [1.0, 0, 0])
        np.testing.assert_array_equal(xi, [0, 0, 1, 0, -1, 0])  # v = -w x q = -(0, 1, 0)
        M = exp_se3(np.pi / 2 * xi)
        np.testing.assert_allclose(M @ [0, 0, 0, 1.0], [1, -1, 0, 1], atol=1e-15)
        np.testing.assert_allclose(M @ [1.0, 0, 5, 1], [1, 0, 5, 1], atol=1e-15)  # axis points fixed

    def test_no_pitch_points_on_axis_fixed(self):
        w = np.array([0.0, 0.6, 0.8])
        q = np.array([0.3, -0.2, 1.0])
        M = exp_se3(1.3 * rotation_twist(w, q))
        np.testing.assert_allclose(M[:3, :3] @ (q + 2 * w) + M[:3, 3], q + 2 * w, atol=1e-14)

    def test_broadcasts(self):
        assert rotation_twist(np.eye(3), [0.0, 0, 1]).shape == (3, 6)
