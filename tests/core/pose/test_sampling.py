"""Sampling of neighbouring start poses (paper §2.4)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from drapecap.core.camera import Camera, look_at
from drapecap.core.kinematics.skinning import Skin
from drapecap.core.correspondence.target_lines import LineCorrespondences
from drapecap.core.pose.sampling import best_of_samples, perturbed_poses
from drapecap.core.pose.solver import SolverOptions, solve_pose

from ..kinematics.synthetic_chain import lower_body, segment_points


@pytest.fixture(scope="module")
def chain():
    return lower_body()[0]


class TestPerturbedPoses:
    def test_seeded_and_first_is_current(self, chain):
        x = chain.rest_pose()
        x[chain.layout.index("shin.L:0")] = 0.5
        spreads = np.full(chain.layout.size, 0.1)
        a = perturbed_poses(chain, x, spreads, 5, seed=3)
        b = perturbed_poses(chain, x, spreads, 5, seed=3)
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(a[0], x)
        assert not np.allclose(a[1], a[2])
        assert not np.allclose(perturbed_poses(chain, x, spreads, 5, seed=4)[1:], a[1:])

    def test_spreads_in_increment_units(self, chain):
        x = chain.rest_pose()
        x[:6] = [0.2, 0.1, -0.3, 0.5, 0.0, 0.1]
        x[6:] = 0.3  # away from the limits
        spreads = np.zeros(chain.layout.size)
        spreads[2] = 0.05  # root yaw, rad
        spreads[3] = 0.02  # root joint x, m
        spreads[chain.layout.index("thigh.L:0")] = 0.1
        starts = perturbed_poses(chain, x, spreads, 3000, seed=0, include_current=False)
        d = np.array([chain.local(x, s) for s in starts])
        np.testing.assert_allclose(d.std(axis=0)[[2, 3, chain.layout.index("thigh.L:0")]], [0.05, 0.02, 0.1],
                                   rtol=0.05)
        others = np.ones(chain.layout.size, bool)
        others[[2, 3, chain.layout.index("thigh.L:0")]] = False
        np.testing.assert_allclose(d[:, others], 0, atol=1e-12)

    def test_limits_respected(self, chain):
        starts = perturbed_poses(chain, chain.rest_pose(), np.full(chain.layout.size, 2.0), 200, seed=1)
        assert np.all(starts[:, 6:] >= chain.limits[:, 0]) and np.all(starts[:, 6:] <= chain.limits[:, 1])

    def test_bad_input(self, chain):
        with pytest.raises(ValueError, match="non-negative"):
            perturbed_poses(chain, chain.rest_pose(), -np.ones(chain.layout.size), 3)
        with pytest.raises(ValueError, match="sampling spreads: expected"):
            perturbed_poses(chain, chain.rest_pose(), np.ones(3), 3)
        with pytest.raises(ValueError, match="count must be >= 1"):
            perturbed_poses(chain, chain.rest_pose(), np.ones(chain.layout.size), 0)


class TestBestOfSamples:
    def test_keeps_smallest_error(self, chain):
        target = chain.rest_pose() + 0.2
        res = best_of_samples(chain, chain.rest_pose(), solve=lambda s: s,
                              error=lambda s: float(np.linalg.norm(s - target)),
                              spreads=np.full(chain.layout.size, 0.2), count=20, seed=0)
        errs = np.linalg.norm(res.starts - target, axis=1)
        assert res.best_index == int(np.argmin(errs))
        np.testing.assert_array_equal(res.best, res.starts[res.best_index])
        assert res.best_error == pytest.approx(errs.min(), abs=0)
        np.testing.assert_allclose(res.errors, errs)

    def test_stop_below_skips_the_rest(self, chain):
        calls = []

        def solve(s):
            calls.append(s)
            return s

        res = best_of_samples(chain, chain.rest_pose(), solve, error=lambda s: 0.0 if len(calls) == 3 else 1.0,
                              spreads=np.full(chain.layout.size, 0.1), count=10, seed=0, stop_below=0.5)
        assert len(calls) == 3 and res.best_index == 2 and len(res.starts) == 3
        np.testing.assert_array_equal(res.errors, [1.0, 1.0, 0.0])

    def test_nan_errors_lose(self, chain):
        res = best_of_samples(chain, chain.rest_pose(), solve=lambda s: s,
                              error=lambda s: float("nan") if s[0] == 0 else 1.0,
                              spreads=np.full(chain.layout.size, 0.1), count=3, seed=0)
        assert res.best_index != 0 and res.errors[0] == np.inf

    def test_escapes_a_local_minimum_of_icp(self):
        """ICP-style tracking (correspondences = nearest observed pixel, re-matched every round) from
        a start 45 deg off in yaw (outside ICP's ~20-30 deg basin here) sticks in a local minimum; sampling start poses finds the truth."""
        chain, segments = lower_body()
        V, W = segment_points(chain, segments, per_segment=25, seed=0)
        skin = Skin(chain, V, W)
        cams = []
        for k, a in enumerate(np.deg2rad([20, 110, 200, 290])):
            R, t = look_at([4 * np.cos(a), 4 * np.sin(a), 1.3], [0, 0, 0.6])
            cams.append(Camera(f"cam{k}", [[1000, 0, 640], [0, 1000, 360], [0, 0, 1]], [], R, t, (1280, 720)))
        truth = chain.rest_pose()
        truth[chain.layout.index("shin.L:0")] = 0.8
        truth[chain.layout.index("thigh.R:0")] = -0.6
        X = skin.pose_points(chain.forward(truth))
        observed = [c.project(X) for c in cams]
        trees = [cKDTree(o) for o in observed]
        N = len(X)
        opts = SolverOptions(max_iterations=5)

        def icp(start):
            x = start
            for _ in range(20):
                Xs = skin.pose_points(chain.forward(x))
                uv = np.concatenate([observed[c][trees[c].query(cam.project(Xs))[1]] for c, cam in enumerate(cams)])
                corr = LineCorrespondences.from_pixels(cams, np.repeat(np.arange(4), N), np.tile(np.arange(N), 4), uv)
                x = solve_pose(skin, corr, x, opts).pose
            return x

        def error(x):  # mean distance (px) of projected model points to the nearest observed pixel
            Xs = skin.pose_points(chain.forward(x))
            return float(np.mean([trees[c].query(cam.project(Xs))[0].mean() for c, cam in enumerate(cams)]))

        bad = chain.retract(truth, np.r_[0, 0, np.deg2rad(45), np.zeros(chain.layout.size - 3)])
        single = icp(bad)
        spreads = np.r_[0.0, 0.0, 0.6, np.zeros(3), np.full(chain.n_dofs, 0.05)]
        res = best_of_samples(chain, bad, icp, error, spreads, count=8, seed=0)
        print(f"\nICP from 45 deg off in yaw: single start {error(single):.1f} px, "
              f"best of 8 starts {res.best_error:.2e} px (start {res.best_index}); errors {np.round(res.errors, 1)}")
        assert error(single) > 1.0
        assert res.best_error < 1e-6
        assert max(np.abs(chain.local(truth, res.best))) < 1e-6
