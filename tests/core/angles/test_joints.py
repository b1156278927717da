"""Joint-angle conventions: geometric meaning of every sign, round trips, shapes."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from drapecap.core.angles import (
    ANGLE_COLUMNS,
    ankle_angles,
    axis_rotation,
    body_angles,
    cardan_xzy,
    hip_angles,
    joint_rotation,
    knee_angles,
    pelvis_angles,
    pelvis_rotation,
    rest_frames,
    rotation_xzy,
)


def frame(x: np.ndarray, y: np.ndarray, origin=(0.0, 0.0, 0.0)) -> np.ndarray:
    """(4, 4) world matrix with bone axes X = x, Y = y (unit, orthogonal), Z = X x Y."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    M = np.eye(4)
    M[:3, 0], M[:3, 1], M[:3, 2], M[:3, 3] = x, y, np.cross(x, y), origin
    return M


def deg(a: float) -> tuple[float, float]:
    return np.cos(np.radians(a)), np.sin(np.radians(a))


LEFT = np.array([1.0, 0, 0])
DOWN = np.array([0, 0, -1.0])
UP = np.array([0, 0, 1.0])
FORWARD = np.array([0, -1.0, 0])
BACK = -FORWARD
PELVIS = frame(LEFT, UP)
THIGH = frame(LEFT, DOWN)


class TestAxisRotation:
    def test_right_handed_quarter_turns(self):
        np.testing.assert_allclose(axis_rotation(2, np.pi / 2) @ [1, 0, 0], [0, 1, 0], atol=1e-15)
        np.testing.assert_allclose(axis_rotation(0, np.pi / 2) @ [0, 1, 0], [0, 0, 1], atol=1e-15)
        np.testing.assert_allclose(axis_rotation(1, np.pi / 2) @ [0, 0, 1], [1, 0, 0], atol=1e-15)

    def test_batched_shape(self):
        assert axis_rotation(1, np.zeros((5, 2))).shape == (5, 2, 3, 3)


class TestCardanXzy:
    def test_matches_scipy_intrinsic_xzy(self):
        rng = np.random.default_rng(0)
        abc = rng.uniform(-1.2, 1.2, size=(50, 3))
        R = Rotation.from_euler("XZY", abc).as_matrix()
        np.testing.assert_allclose(cardan_xzy(R), abc, atol=1e-12)

    def test_rotation_xzy_round_trip(self):
        abc = np.array([[0.3, -0.2, 0.5], [-1.0, 0.7, -2.5]])
        np.testing.assert_allclose(cardan_xzy(rotation_xzy(abc)), abc, atol=1e-12)


class TestRestFrames:
    def test_axes_and_handedness(self):
        frames = rest_frames()
        for name, R in frames.items():
            np.testing.assert_allclose(R[:, 0], LEFT, err_msg=name)
            np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-15)
            assert np.linalg.det(R) == pytest.approx(1.0)
        np.testing.assert_allclose(frames["pelvis"][:, 1], UP)
        np.testing.assert_allclose(frames["shin.R"][:, 1], DOWN)
        np.testing.assert_allclose(frames["foot.L"][:, 1], FORWARD)

    def test_rest_pose_gives_zero_angles(self):
        world = {k: np.block([[R, np.zeros((3, 1))], [np.zeros((1, 3)), np.ones((1, 1))]])
                 for k, R in rest_frames().items()}
        out = body_angles(world)
        for k in ANGLE_COLUMNS:
            assert out[k] == pytest.approx(0.0, abs=1e-12), k


class TestKneeAngles:
    @pytest.mark.parametrize("side", ["L", "R"])
    def test_shank_backward_is_positive_flexion(self, side):
        c, s = deg(30.0)
        shin = frame(LEFT, c * DOWN + s * BACK)
        out = knee_angles(THIGH, shin, side)
        assert out["flexion"] == pytest.approx(30.0, abs=1e-12)
        assert out["adduction"] == pytest.approx(0.0, abs=1e-12)

    def test_flexion_is_relative_to_the_thigh(self):
        c, s = deg(50.0)
        thigh = frame(LEFT, c * DOWN + s * FORWARD)  # hip flexed 50 deg, shank vertical
        out = knee_angles(thigh, frame(LEFT, DOWN), "L")
        assert out["flexion"] == pytest.approx(50.0, abs=1e-12)


class TestHipAngles:
    @pytest.mark.parametrize("side", ["L", "R"])
    def test_thigh_forward_is_flexion(self, side):
        c, s = deg(40.0)
        out = hip_angles(PELVIS, frame(LEFT, c * DOWN + s * FORWARD), side)
        assert out["flexion"] == pytest.approx(40.0, abs=1e-12)
        assert out["abduction"] == pytest.approx(0.0, abs=1e-12)

    def test_foot_away_from_midline_is_abduction(self):
        c, s = deg(20.0)
        left = hip_angles(PELVIS, frame(c * LEFT - s * DOWN, c * DOWN + s * LEFT), "L")
        right = hip_angles(PELVIS, frame(c * LEFT + s * DOWN, c * DOWN - s * LEFT), "R")
        assert left["abduction"] == pytest.approx(20.0, abs=1e-12)
        assert right["abduction"] == pytest.approx(20.0, abs=1e-12)

    def test_front_turning_medially_is_internal_rotation(self):
        c, s = deg(25.0)
        # Left thigh: its front (-Z = forward) turns toward the right (-X); X turns toward forward.
        left = hip_angles(PELVIS, frame(c * LEFT + s * FORWARD, DOWN), "L")
        right = hip_angles(PELVIS, frame(c * LEFT - s * FORWARD, DOWN), "R")
        assert left["internal_rotation"] == pytest.approx(25.0, abs=1e-12)
        assert right["internal_rotation"] == pytest.approx(25.0, abs=1e-12)

    def test_bad_side(self):
        with pytest.raises(ValueError, match="side"):
            hip_angles(PELVIS, THIGH, "left")


class TestAnkleAngles:
    @pytest.mark.parametrize("side", ["L", "R"])
    def test_toes_up_is_dorsiflexion(self, side):
        c, s = deg(15.0)
        foot = frame(LEFT, c * FORWARD + s * UP)
        assert ankle_angles(THIGH, foot, side)["dorsiflexion"] == pytest.approx(15.0, abs=1e-12)

    def test_sole_turning_medially_is_inversion(self):
        c, s = deg(10.0)
        # Left foot inverted: the medial (right, -X) edge rises, so X (left) tips down.
        left = ankle_angles(THIGH, frame(c * LEFT + s * DOWN, FORWARD), "L")
        right = ankle_angles(THIGH, frame(c * LEFT + s * UP, FORWARD), "R")
        assert left["inversion"] == pytest.approx(10.0, abs=1e-12)
        assert right["inversion"] == pytest.approx(10.0, abs=1e-12)

    def test_toes_in_is_adduction(self):
        c, s = deg(12.0)
        left = ankle_angles(THIGH, frame(c * LEFT + s * FORWARD, c * FORWARD - s * LEFT), "L")
        assert left["adduction"] == pytest.approx(12.0, abs=1e-12)


class TestPelvisAngles:
    def test_yaw_counter_clockwise_from_above(self):
        # Facing -Y at rest; yaw +90 deg faces +X, so the left side (+X at rest) points to +Y.
        M = frame([0, 1.0, 0], UP, origin=(0.1, 0.2, 0.9))
        out = pelvis_angles(M)
        assert out["pelvis_yaw"] == pytest.approx(90.0, abs=1e-12)
        assert (out["pelvis_x"], out["pelvis_y"], out["pelvis_z"]) == (0.1, 0.2, 0.9)

    def test_anterior_tilt_and_left_drop(self):
        c, s = deg(10.0)
        assert pelvis_angles(frame(LEFT, c * UP + s * FORWARD))["pelvis_tilt"] == pytest.approx(10.0, abs=1e-12)
        assert pelvis_angles(frame(c * LEFT + s * DOWN, c * UP + s * LEFT))["pelvis_list"] == pytest.approx(
            10.0, abs=1e-12)

    def test_needs_4x4(self):
        with pytest.raises(ValueError, match="pelvis"):
            pelvis_angles(np.eye(3))


class TestJointRotation:
    @pytest.mark.parametrize("side", ["L", "R"])
    def test_round_trip_through_world_matrices(self, side):
        rng = np.random.default_rng(1)
        rest = rest_frames()
        hip = {"flexion": 35.0, "abduction": -8.0, "internal_rotation": 12.0}
        knee = {"flexion": 62.0, "adduction": 3.0, "internal_rotation": -4.0}
        ankle = {"dorsiflexion": -17.0, "adduction": 6.0, "inversion": 9.0}
        P = pelvis_rotation(*rng.uniform(-40, 40, 3))
        T = P @ rest["pelvis"].T @ rest[f"thigh.{side}"] @ joint_rotation("hip", side, hip)
        S = T @ joint_rotation("knee", side, knee)
        F = S @ rest[f"shin.{side}"].T @ rest[f"foot.{side}"] @ joint_rotation("ankle", side, ankle)
        for got, want in ((hip_angles(P, T, side), hip), (knee_angles(T, S, side), knee),
                          (ankle_angles(S, F, side), ankle)):
            for k, v in want.items():
                assert got[k] == pytest.approx(v, abs=1e-10), k

    def test_unknown_names(self):
        with pytest.raises(ValueError, match="knee"):
            joint_rotation("knee", "L", {"dorsiflexion": 3.0})


class TestPelvisRotation:
    def test_round_trip(self):
        R = pelvis_rotation(120.0, -7.0, 4.0)
        M = np.eye(4)
        M[:3, :3] = R
        out = pelvis_angles(M)
        assert (out["pelvis_yaw"], out["pelvis_tilt"], out["pelvis_list"]) == pytest.approx((120.0, -7.0, 4.0))


class TestBodyAngles:
    def test_columns_and_batching(self):
        world = {k: np.broadcast_to(np.block([[R, np.zeros((3, 1))], [np.zeros((1, 3)), np.ones((1, 1))]]),
                                    (7, 4, 4)) for k, R in rest_frames().items()}
        out = body_angles(world)
        assert tuple(out) == ANGLE_COLUMNS
        assert all(v.shape == (7,) for v in out.values())

    def test_missing_bone_named(self):
        with pytest.raises(KeyError, match="foot.R"):
            body_angles({k: np.eye(4) for k in ("pelvis", "thigh.L", "shin.L", "foot.L", "thigh.R", "shin.R")})
