"""The pose solver with the real Pose2Sim demo rig (4 portrait cameras, real lens distortion)."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.calibration import load_calibration
from drapecap.core.kinematics.skinning import Skin
from drapecap.core.kinematics.synthetic import lower_body, segment_points
from drapecap.core.pose.correspondences import LineCorrespondences
from drapecap.core.pose.solver import SolverOptions, solve_pose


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
