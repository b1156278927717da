"""core/filtering/rotations.py: quaternion and axis-angle curves filtered as a unit."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from drapecap.core.filtering import (FilterError, filter_axis_angles, filter_quaternions, sign_continuous,
                                     zero_phase_lowpass)

FPS, CUTOFF = 60.0, 6.0
FRAMES = np.arange(0, 180)


def slow_rotation() -> Rotation:
    """A rotation about a fixed tilted axis, angle oscillating at 1 Hz (well below the cut-off)."""
    t = FRAMES / FPS
    axis = np.array([0.3, 0.8, 0.52]) / np.linalg.norm([0.3, 0.8, 0.52])
    return Rotation.from_rotvec(np.outer(0.9 * np.sin(2 * np.pi * t), axis))


class TestSignContinuous:
    def test_flips_to_positive_dot(self):
        q = np.array([[0, 0, 0, 1.0], [0, 0, 0, -1.0], [0, 0.1, 0, -0.995]])
        out = sign_continuous(q)
        assert out[:, 3].tolist() == [1.0, 1.0, 0.995]
        assert out[2, 1] == -0.1

    def test_restarts_at_gaps(self):
        q = np.array([[0, 0, 0, 1.0], [0, 0, 0, -1.0]])
        assert np.array_equal(sign_continuous(q, np.array([0, 5])), q)


class TestFilterQuaternions:
    def test_sign_flips_do_not_disturb_the_result(self):
        r = slow_rotation()
        q = r.as_quat()
        flipped = q * np.where(np.arange(len(q)) % 3 == 0, -1.0, 1.0)[:, None]
        out = filter_quaternions(flipped, FRAMES, FPS, CUTOFF)
        assert np.allclose(np.linalg.norm(out, axis=1), 1.0, atol=1e-12)
        err = (Rotation.from_quat(out) * r.inv()).magnitude()
        assert np.degrees(err).max() < 0.5

    def test_matches_componentwise_filter_renormalised(self):
        q = slow_rotation().as_quat()
        want = zero_phase_lowpass(q, FRAMES, FPS, CUTOFF)
        want /= np.linalg.norm(want, axis=1, keepdims=True)
        assert np.allclose(filter_quaternions(q, FRAMES, FPS, CUTOFF), want, atol=1e-12)

    def test_removes_jitter(self):
        r = slow_rotation()
        noise = Rotation.from_rotvec(np.random.default_rng(2).normal(scale=np.radians(2.0), size=(len(FRAMES), 3)))
        noisy = (noise * r).as_quat()
        out = filter_quaternions(noisy, FRAMES, FPS, CUTOFF)
        before = np.degrees((noise * r * r.inv()).magnitude()).mean()
        after = np.degrees((Rotation.from_quat(out) * r.inv()).magnitude()).mean()
        assert after < 0.5 * before

    def test_short_run_returned_exactly(self):
        q = np.array([[0, 0, 0, 2.0], [0, 0, 0, -1.0], [0.1, 0, 0, 1.0]])
        assert np.array_equal(filter_quaternions(q, np.arange(3), FPS, CUTOFF), q)
        long_q = np.vstack([slow_rotation().as_quat() * 1.1, q])
        frames = np.concatenate([FRAMES, FRAMES[-1] + 10 + np.arange(3)])
        out = filter_quaternions(long_q, frames, FPS, CUTOFF)
        assert np.array_equal(out[-3:], q)
        assert np.allclose(np.linalg.norm(out[:-3], axis=1), 1.0)

    def test_bad_shape_and_zero(self):
        with pytest.raises(FilterError, match=r"shape \(F, 4\)"):
            filter_quaternions(np.zeros((3, 3)), np.arange(3), FPS, CUTOFF)
        with pytest.raises(FilterError, match="zero quaternion at sample 1"):
            filter_quaternions(np.array([[0, 0, 0, 1.0], [0, 0, 0, 0]]), np.arange(2), FPS, CUTOFF)


class TestFilterAxisAngles:
    def test_round_trip_of_a_slow_rotation(self):
        r = slow_rotation()
        rv = r.as_rotvec()
        angle = np.linalg.norm(rv, axis=1)
        axis = np.where(angle[:, None] > 0, rv / np.where(angle > 0, angle, 1)[:, None], [0, 1.0, 0])
        out = filter_axis_angles(np.column_stack([angle, axis]), FRAMES, FPS, CUTOFF)
        back = Rotation.from_rotvec(out[:, 1:] * out[:, :1])
        assert np.allclose(np.linalg.norm(out[:, 1:], axis=1), 1.0)
        assert np.degrees((back * r.inv()).magnitude()).max() < 0.5

    def test_short_run_returned_exactly(self):
        aa = np.array([[0.5, 0, 0, 2.0], [0.6, 0, 0, 1.0]])
        assert np.array_equal(filter_axis_angles(aa, np.arange(2), FPS, CUTOFF), aa)
