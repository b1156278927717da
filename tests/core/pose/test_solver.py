"""Twist pose solver on a synthetic 4-camera problem (paper §2.1, eqs. 6-8)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from drapecap.core.calibration import load_calibration
from drapecap.core.camera import Camera, look_at
from drapecap.core.kinematics.chain import KinematicChain
from drapecap.core.kinematics.skinning import Skin
from drapecap.core.correspondence.target_lines import CorrespondenceError, LineCorrespondences
from drapecap.core.pose.solver import (SolverOptions, TemporalPrior, line_residuals, line_rows,
                                       solve_pose)

from ..kinematics.synthetic_chain import lower_body, segment_points


@dataclass
class Scene:
    chain: KinematicChain
    skin: Skin
    cameras: list[Camera]
    truth: np.ndarray
    start: np.ndarray
    segment_of_point: np.ndarray  # (N,) joint index of the segment each point was sampled on

    def correspondences(self, noise_px: float = 0.0, seed: int = 0, keep=None) -> LineCorrespondences:
        X = self.skin.pose_points(self.chain.forward(self.truth))
        N = len(X)
        idx = np.arange(N) if keep is None else np.flatnonzero(keep)
        ci = np.repeat(np.arange(len(self.cameras)), idx.size)
        pts = np.tile(idx, len(self.cameras))
        uv = np.concatenate([c.project(X[idx]) for c in self.cameras])
        uv += np.random.default_rng(seed).normal(scale=noise_px, size=uv.shape) if noise_px else 0.0
        return LineCorrespondences.from_pixels(self.cameras, ci, pts, uv)


def make_cameras(distances=(4.0, 4.0, 4.0, 4.0)) -> list[Camera]:
    cams = []
    for k, (a, r) in enumerate(zip(np.deg2rad([20, 110, 200, 290]), distances)):
        R, t = look_at([r * np.cos(a), r * np.sin(a), 1.3], [0, 0, 0.6])
        cams.append(Camera(f"cam{k}", [[1000, 0, 640], [0, 1000, 360], [0, 0, 1]], [0.05, -0.02, 0, 0], R, t,
                           (1280, 720)))
    return cams


def perturbation(chain: KinematicChain, rng) -> np.ndarray:
    """Root 10 deg about a random axis and 10 cm, every joint +-15 deg."""
    axis = rng.normal(size=3)
    shift = rng.normal(size=3)
    d = np.r_[np.deg2rad(10) * axis / np.linalg.norm(axis), 0.10 * shift / np.linalg.norm(shift),
              np.deg2rad(15) * rng.choice([-1.0, 1.0], chain.n_dofs)]
    return d


@pytest.fixture(scope="module")
def scene() -> Scene:
    chain, segments = lower_body()
    V, W = segment_points(chain, segments, per_segment=40, seed=0, blend_length=0.05)
    seg = np.repeat([chain.joint_index(n) for n in segments], 40)
    rng = np.random.default_rng(1)
    truth = np.r_[0.05, -0.1, 0.3, 0.2, 0.1, 0.05, rng.uniform(-0.3, 0.3, chain.n_dofs)]
    for name in ("shin.L:0", "shin.R:0"):
        truth[chain.layout.index(name)] = 0.6
    start = chain.retract(truth, perturbation(chain, rng))
    return Scene(chain, Skin(chain, V, W, name="legs"), make_cameras(), truth, start, seg)


def pose_error(chain: KinematicChain, truth: np.ndarray, x: np.ndarray) -> tuple[float, float, float]:
    """Root rotation (rad), root translation (m), max joint angle error (rad)."""
    e = chain.local(truth, x)
    return float(np.linalg.norm(e[:3])), float(np.linalg.norm(e[3:6])), float(np.max(np.abs(e[6:])))


class TestLineResiduals:
    def test_pinned_distance(self):
        # line along z through (1, 0, 0): n = (0, 0, 1), m = (1, 0, 0) x n = (0, -1, 0)
        corr = LineCorrespondences([0], [[0, 0, 1.0]], [[0, -1.0, 0]])
        np.testing.assert_array_equal(line_residuals(np.zeros((1, 3)), corr), [[0, 1, 0]])
        np.testing.assert_array_equal(line_residuals(np.array([[1.0, 0, 7]]), corr), [[0, 0, 0]])

    def test_length_is_perpendicular_distance(self):
        rng = np.random.default_rng(0)
        c, n = rng.normal(size=(20, 3)), rng.normal(size=(20, 3))
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        X = rng.normal(size=(20, 3))
        corr = LineCorrespondences(np.arange(20), n, np.cross(c, n))
        foot = c + np.einsum("ij,ij->i", X - c, n)[:, None] * n
        np.testing.assert_allclose(np.linalg.norm(line_residuals(X, corr), axis=1),
                                   np.linalg.norm(X - foot, axis=1), atol=1e-14)


class TestLineRows:
    def test_rows_are_residual_derivative(self, scene):
        """r(x + delta) ~ r + A delta: A = -[n]x J, the sign of the linear system."""
        chain, skin = scene.chain, scene.skin
        corr = scene.correspondences()
        x = scene.start
        X, J = skin.jacobian(chain.forward(x), corr.indices)
        A = line_rows(J, corr.n)
        eps = 1e-6
        for k in range(chain.layout.size):
            d = np.zeros(chain.layout.size)
            d[k] = eps
            rp = line_residuals(skin.pose_points(chain.forward(chain.retract(x, d)), corr.indices), corr)
            rm = line_residuals(skin.pose_points(chain.forward(chain.retract(x, -d)), corr.indices), corr)
            np.testing.assert_allclose(A[:, :, k], (rp - rm) / (2 * eps), atol=1e-7)

    def test_rank_two_per_correspondence(self, scene):
        corr = scene.correspondences()
        _, J = scene.skin.jacobian(scene.chain.forward(scene.start), corr.indices[:5])
        A = line_rows(J, corr.n[:5])
        assert all(np.linalg.matrix_rank(a, tol=1e-10) == 2 for a in A)
        np.testing.assert_allclose(np.einsum("mi,mip->mp", corr.n[:5], A), 0, atol=1e-15)  # no row along n


class TestSolvePose:
    @pytest.mark.parametrize("method", ["cholesky", "qr", "lstsq"])
    def test_exact_correspondences_recover_truth(self, scene, method):
        sol = solve_pose(scene.skin, scene.correspondences(), scene.start, SolverOptions(method=method))
        rot, trans, joint = pose_error(scene.chain, scene.truth, sol.pose)
        assert sol.converged, sol.reason
        assert rot < 1e-9 and trans < 1e-9 and joint < 1e-9, (rot, trans, joint)
        assert sol.rms_history[0] > 0.05 and sol.rms_history[-1] < 1e-12
        assert np.all(np.diff(sol.cost_history) <= 0)
        assert sol.iterations <= 10
        assert len(sol.cost_history) == len(sol.rms_history) == sol.iterations + 1

    @pytest.mark.parametrize("yaw_true, yaw_start", [(179, 170), (-179, 175), (180, -170)])
    def test_root_rotation_across_pi(self, scene, yaw_true, yaw_start):
        truth = scene.truth.copy()
        truth[:3] = [0, 0, np.deg2rad(yaw_true)]
        moved = Scene(scene.chain, scene.skin, scene.cameras, truth, truth, scene.segment_of_point)
        start = truth.copy()
        start[:3] = [0.05, 0, np.deg2rad(yaw_start)]
        sol = solve_pose(scene.skin, moved.correspondences(), start)
        assert sol.converged and max(pose_error(scene.chain, truth, sol.pose)) < 1e-9

    def test_half_pixel_noise(self, scene):
        sol = solve_pose(scene.skin, scene.correspondences(noise_px=0.5, seed=3), scene.start)
        rot, trans, joint = pose_error(scene.chain, scene.truth, sol.pose)
        print(f"\n0.5 px noise: root {np.rad2deg(rot):.3f} deg, {trans * 1000:.2f} mm; "
              f"max joint error {np.rad2deg(joint):.3f} deg; rms line distance {sol.rms_history[-1] * 1000:.2f} mm")
        assert sol.converged
        assert np.rad2deg(rot) < 0.3 and trans < 1e-3 and np.rad2deg(joint) < 1.0

    def test_zero_weights_ignore_outliers(self, scene):
        corr = scene.correspondences()
        rng = np.random.default_rng(4)
        bad = rng.random(len(corr)) < 0.1
        corr.m[bad] = np.cross(corr.origins[bad] + 0.3, corr.n[bad])  # lines shifted by 30 cm
        dirty = solve_pose(scene.skin, corr, scene.start)
        corr.weights = np.where(bad, 0.0, 1.0)
        clean = solve_pose(scene.skin, corr, scene.start)
        assert max(pose_error(scene.chain, scene.truth, clean.pose)) < 1e-9
        assert max(pose_error(scene.chain, scene.truth, dirty.pose)) > 1e-3

    def test_joint_limits_respected(self, scene):
        chain = scene.chain
        k = chain.layout.index("shin.L:0") - 6
        saved = chain.limits.copy()
        try:
            chain.limits[k] = [0.0, 0.4]  # the true knee angle 0.6 is out of range
            start = scene.start.copy()
            start[6 + k] = 1.5  # starts out of range too
            sol = solve_pose(scene.skin, scene.correspondences(), start)
            ang = sol.pose[6:]
            assert np.all(ang >= chain.limits[:, 0]) and np.all(ang <= chain.limits[:, 1])
            assert ang[k] == 0.4
        finally:
            chain.limits[:] = saved

    def test_bound_crossed_on_the_way_still_converges(self, scene):
        chain = scene.chain
        k = chain.layout.index("shin.R:0") - 6
        truth = scene.truth.copy()
        truth[6 + k] = 0.02  # 1.1 deg from the knee's lower limit 0
        moved = Scene(chain, scene.skin, scene.cameras, truth, scene.start, scene.segment_of_point)
        start = scene.start.copy()
        start[6 + k] = 0.5
        sol = solve_pose(scene.skin, moved.correspondences(), start)
        assert np.all(sol.pose[6:] >= chain.limits[:, 0])
        assert max(pose_error(chain, truth, sol.pose)) < 1e-9

    def test_unobservable_dofs_follow_prior(self, scene):
        chain = scene.chain
        foot = chain.joint_index("foot.L")
        keep = scene.segment_of_point != foot  # no correspondences on the left foot
        dofs = 6 + np.flatnonzero(chain.dof_joint == foot)
        prev = scene.truth + 0.05
        prev[dofs] = [0.3, -0.2]
        start = scene.start.copy()
        corr = scene.correspondences(keep=keep)
        bias = []
        for w in (1e-4, 1e-5):
            sol = solve_pose(scene.skin, corr, start, prior=TemporalPrior(prev, np.full(chain.layout.size, w)))
            np.testing.assert_allclose(sol.pose[dofs], [0.3, -0.2], atol=1e-9)
            e = chain.local(scene.truth, sol.pose)
            e[dofs] = 0
            bias.append(np.max(np.abs(e)))
        print(f"\nprior pulling 0.05 away: bias of observed DoFs {bias[0]:.2e} (w=1e-4), {bias[1]:.2e} (w=1e-5)")
        assert bias[0] < 1e-4  # the weak prior barely biases observed DoFs ...
        assert 8 < bias[0] / bias[1] < 12  # ... and in proportion to its weight
        without = solve_pose(scene.skin, scene.correspondences(keep=keep), start)
        np.testing.assert_allclose(without.pose[dofs], start[dofs], atol=1e-12)  # no data, no prior: stays put

    def test_prior_alone_returns_previous_pose(self, scene):
        chain = scene.chain
        empty = LineCorrespondences(np.zeros(0, int), np.zeros((0, 3)), np.zeros((0, 3)))
        sol = solve_pose(scene.skin, empty, scene.start,
                         prior=TemporalPrior(scene.truth, np.ones(chain.layout.size)))
        assert max(pose_error(chain, scene.truth, sol.pose)) < 1e-9

    def test_pixel_normalisation_helps_with_far_cameras(self):
        """Two cameras at 2.5 m and two at 10 m (same lens): weighting by pixels is more accurate."""
        chain, segments = lower_body()
        V, W = segment_points(chain, segments, per_segment=40, seed=0)
        skin = Skin(chain, V, W)
        rng = np.random.default_rng(1)
        truth = chain.clamp(np.r_[0.05, -0.1, 0.3, 0.2, 0.1, 0.05, rng.uniform(-0.3, 0.3, chain.n_dofs)])
        s = Scene(chain, skin, make_cameras((2.5, 10.0, 2.5, 10.0)), truth, truth, np.zeros(0))
        errs = {"none": [], "pixels": []}
        for seed in range(6):
            corr = s.correspondences(noise_px=0.5, seed=seed)
            for mode in errs:
                sol = solve_pose(skin, corr, truth, SolverOptions(normalise=mode))
                e = chain.local(truth, sol.pose)
                errs[mode].append(np.sqrt(np.mean(e[6:] ** 2)))
        none, pix = np.rad2deg(np.mean(errs["none"])), np.rad2deg(np.mean(errs["pixels"]))
        print(f"\nRMS joint error, 0.5 px noise, cameras at 2.5 m and 10 m: none {none:.3f} deg, pixels {pix:.3f} deg")
        assert pix < 0.8 * none

    def test_bad_input(self, scene):
        corr = scene.correspondences()
        bare = LineCorrespondences(corr.indices, corr.n, corr.m)
        with pytest.raises(CorrespondenceError, match="needs line origins"):
            solve_pose(scene.skin, bare, scene.start, SolverOptions(normalise="angle"))
        with pytest.raises(ValueError, match="temporal prior: weights"):
            solve_pose(scene.skin, corr, scene.start, prior=TemporalPrior(scene.truth, np.ones(3)))
        with pytest.raises(ValueError, match=f"start pose: expected {scene.chain.layout.size} values"):
            solve_pose(scene.skin, corr, scene.start[:-1])
        with pytest.raises(ValueError, match="method must be"):
            solve_pose(scene.skin, corr, scene.start, SolverOptions(method="svd"))


# The solver with the real Pose2Sim demo rig (4 portrait cameras, real lens distortion).

@pytest.fixture(scope="module")
def rig(shared_data):
    path = shared_data / "calibration" / "pose2sim_Calib_scene.toml"
    if not path.is_file():
        pytest.skip(f"missing {path}")
    return load_calibration(path)


def look_point(cameras) -> np.ndarray:
    """(3,) least-squares closest point to all optical axes, metres."""
    A = sum(np.eye(3) - np.outer(c.optical_axis, c.optical_axis) for c in cameras)
    b = sum((np.eye(3) - np.outer(c.optical_axis, c.optical_axis)) @ c.center for c in cameras)
    return np.linalg.solve(A, b)


class TestSolvePoseRealRig:
    def test_recovers_pose_through_real_distortion(self, rig):
        cams = rig.cameras
        assert len(cams) == 4 and all(c.has_distortion for c in cams)
        chain, segments = lower_body()
        V, W = segment_points(chain, segments, per_segment=40, seed=0, blend_length=0.05)
        skin = Skin(chain, V, W)
        rng = np.random.default_rng(0)
        p = look_point(cams)
        truth = np.r_[0.0, 0.0, 0.4, p[0], p[1], 0.0, rng.uniform(-0.3, 0.3, chain.n_dofs)]
        truth[chain.layout.index("shin.L:0")] = 0.7
        truth = chain.clamp(truth)
        X = skin.pose_points(chain.forward(truth))
        N = len(X)
        uv = [c.project(X) for c in cams]
        for c, u in zip(cams, uv):  # the synthetic body is inside every view and in front of it
            assert np.all(c.world_to_camera(X)[:, 2] > 1.0)
            assert np.all((u >= 0) & (u < c.size)), c.name
        ci, idx = np.repeat(np.arange(4), N), np.tile(np.arange(N), 4)
        start = chain.retract(truth, np.r_[np.deg2rad(10) * np.array([0.6, 0, 0.8]), 0.1, 0, 0,
                                           np.deg2rad(15) * rng.choice([-1.0, 1.0], chain.n_dofs)])

        exact = LineCorrespondences.from_pixels(cams, ci, idx, np.concatenate(uv))
        sol = solve_pose(skin, exact, start)
        assert sol.converged
        assert np.max(np.abs(chain.local(truth, sol.pose))) < 1e-8

        noisy = LineCorrespondences.from_pixels(cams, ci, idx, np.concatenate(uv) + rng.normal(scale=0.5, size=(4 * N, 2)))
        for mode in ("none", "pixels"):
            sol = solve_pose(skin, noisy, start, SolverOptions(normalise=mode))
            e = chain.local(truth, sol.pose)
            print(f"\nPose2Sim rig, 0.5 px noise, normalise={mode}: root {np.rad2deg(np.linalg.norm(e[:3])):.3f} deg, "
                  f"{np.linalg.norm(e[3:6]) * 1000:.2f} mm, joints max {np.rad2deg(np.abs(e[6:]).max()):.3f} deg, "
                  f"{sol.iterations} iterations")
            assert np.rad2deg(np.linalg.norm(e[:3])) < 0.3 and np.linalg.norm(e[3:6]) < 1e-3
            assert np.rad2deg(np.abs(e[6:]).max()) < 1.0
