"""core/tracker/pelvis_tilt.py: the pelvis tilt that leaves the legs in place."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from drapecap.core.kinematics.chain import KinematicChain
from drapecap.core.kinematics.skinning import Skin
from drapecap.core.kinematics.twist import log_so3
from drapecap.core.tracker.pelvis_tilt import ankle_dofs, hip_dofs, tilt_dofs, tilted
from drapecap.core.tracker.settings import SegmentationSettings, TiltSearchSettings, TrackerSettings
from drapecap.core.tracker.timing import StageTimer

from ..kinematics.synthetic_chain import lower_body
from .capsule_scene import backgrounds, capsule_model, render_skirted, ring_cameras, skirted, tube, walk_poses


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


class TestHipDofs:
    def test_flexion_and_long_axis_rotation_of_each_hip(self, chain):
        assert hip_dofs(chain, 0) == [6, 12]
        assert hip_dofs(chain, 2) == [8, 14]
        assert [chain.layout.names[i] for i in hip_dofs(chain, 2)] == ["thigh.L:2", "thigh.R:2"]


def three_dof_ankles(chain: KinematicChain) -> KinematicChain:
    """``chain`` with the feet turning about the world axes X, Y, Z (the subject chain's three ankle DoFs)."""
    return KinematicChain([replace(j, axes=np.eye(3), limits=None) if j.name.startswith("foot") else j
                           for j in chain.joints])


class TestAnkleDofs:
    def test_the_middle_dof_of_each_three_dof_ankle(self, chain):
        feet = three_dof_ankles(chain)
        assert ankle_dofs(feet, 1) == [11, 18]
        assert [feet.layout.names[i] for i in ankle_dofs(feet, 1)] == ["foot.L:1", "foot.R:1"]
        assert ankle_dofs(feet, 0) == [10, 17]

    def test_two_dof_ankles_are_not_matched(self, chain):
        assert ankle_dofs(chain, 1) == []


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


class TestRootTilt:
    """core.pose.solver.root_tilt: the tilt the upright prior pulls on, measured like pelvis_tilt.tilted turns it."""

    def test_rest_is_zero_and_yaw_does_not_tilt(self, chain):
        from drapecap.core.kinematics.twist import exp_so3
        from drapecap.core.pose.solver import root_tilt

        axis = tilt_dofs(chain)[0]
        up = np.array([0.0, 0.0, 1.0])
        assert root_tilt(np.eye(3), axis, up)[0] == 0.0
        assert abs(root_tilt(exp_so3([0, 0, 1.3]), axis, up)[0]) < 1e-12

    @pytest.mark.parametrize("degrees", [-20.0, 7.0])
    def test_tilting_the_pelvis_changes_it_by_the_angle(self, chain, degrees):
        from drapecap.core.pose.solver import root_tilt

        axis = tilt_dofs(chain)[0]
        up = np.array([0.0, 0.0, 1.0])
        x = chain.rest_pose()
        x[2] = 0.8  # a heading
        before = root_tilt(chain.forward(x).root[:3, :3], axis, up)[0]
        after = root_tilt(chain.forward(tilted(chain, x, degrees)).root[:3, :3], axis, up)[0]
        assert np.rad2deg(after - before) == pytest.approx(degrees, abs=1e-9)


class TestUprightPriorInTheSolver:
    """Legs seen, pelvis hidden: the tilt is unobservable; the TiltPrior decides it, nothing else moves."""

    def solve(self, weight: float) -> tuple[float, float]:
        from drapecap.core.correspondence.target_lines import LineCorrespondences
        from drapecap.core.pose.solver import SolverOptions, TemporalPrior, TiltPrior, root_tilt, solve_pose


        chain, segments = lower_body()
        parts = [(tube(a, b, r)[0], chain.joint_index(n)) for n, (a, b, r) in segments.items()
                 if n != chain.names[0]]  # the legs only: the pelvis is hidden
        skin = Skin(chain, np.concatenate([v for v, _ in parts]), np.concatenate([np.full(len(v), j) for v, j in parts]))
        truth = walking_pose(chain)
        start = tilted(chain, truth, 10.0)
        fk = chain.forward(truth)
        X = skin.pose_points(fk)
        cams = ring_cameras()
        ci = np.repeat(np.arange(len(cams)), len(X))
        idx = np.tile(np.arange(len(X)), len(cams))
        uv = np.concatenate([c.project(X) for c in cams])
        corr = LineCorrespondences.from_pixels(cams, ci, idx, uv)
        axis = tilt_dofs(chain)[0]
        up = np.array([0.0, 0.0, 1.0])
        target = root_tilt(fk.root[:3, :3], axis, up)[0]
        prior = TemporalPrior(pose=start, weights=np.zeros(chain.layout.size),
                              tilt=TiltPrior(axis=axis, up=up, target=target, weight=weight))
        sol = solve_pose(skin, corr, start, SolverOptions(max_iterations=20, normalise="pixels"), prior)
        tilt_error = np.rad2deg(root_tilt(sol.fk.root[:3, :3], axis, up)[0] - target)
        legs_moved = float(np.abs(skin.pose_points(sol.fk) - X).max())
        return float(tilt_error), legs_moved

    def test_without_the_prior_the_tilt_stays_where_it_started(self):
        tilt_error, legs_moved = self.solve(0.0)
        assert tilt_error == pytest.approx(10.0, abs=0.5)
        assert legs_moved < 1e-4

    def test_the_prior_brings_it_back_and_the_legs_stay(self):
        tilt_error, legs_moved = self.solve(1e4)
        assert abs(tilt_error) < 0.1
        assert legs_moved < 1e-4


class TestSearchPelvisTilt:
    def test_a_wrong_tilt_is_turned_back(self):
        from drapecap.core.correspondence import target_from_mask
        from drapecap.core.segmentation import foreground_mask
        from drapecap.core.correspondence import silhouette_error
        from drapecap.core.tracker.fit import silhouette_ious
        from drapecap.core.tracker.pelvis_tilt import search_pelvis_tilt, tilted

        model = skirted(capsule_model(), length=0.35)
        cams = ring_cameras()
        plates = backgrounds(cams)
        truth = walk_poses(model, 1)[0]
        images = render_skirted(model, cams, plates, truth, None)
        targets = [target_from_mask(foreground_mask(im, pl)) for im, pl in zip(images, plates)]
        timer = StageTimer()
        wrong = model.pose(model.chain.clamp(tilted(model.chain, truth, 12.0)))
        ious = silhouette_ious(model, cams, targets, wrong, timer)
        settings = TrackerSettings(segmentation=SegmentationSettings(enabled=False),
                                   tilt=TiltSearchSettings(search_deg=8.0, rounds=3))
        best, best_ious, _ = search_pelvis_tilt(model, cams, targets, wrong, ious, None, settings, timer)
        assert silhouette_error(best_ious) < silhouette_error(ious)
        # tilts tried: 12 - 8 = 4 deg, then 4 - 4 = 0: back to the truth's pelvis
        assert np.abs(best.x[:3] - truth[:3]).max() < np.abs(wrong.x[:3] - truth[:3]).max() / 2
