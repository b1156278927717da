"""core/tracker/fit.py: the weights of correspondences under a skirt."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from drapecap.core.tracker.fit import skirt_row_weights
from drapecap.core.tracker.settings import SkirtSettings, TrackerSettings

from .capsule_scene import capsule_model, skirted, walk_poses


class TestSkirtRowWeights:
    def test_body_skirt_and_waist_rows(self):
        model = skirted(capsule_model())
        posed = model.pose(walk_poses(model, 1)[0])
        n = model.skin.n_vertices
        joints = posed.skirt.joints
        waist = int(np.flatnonzero(joints == model.skirt.root_joint)[0])
        leg = int(np.flatnonzero(joints != model.skirt.root_joint)[0])
        bound = model.skin.influence_joints[:, 0]
        pelvis = int(np.flatnonzero((bound == 0) & ~model.covered())[0])  # above the waistband
        shin = int(np.flatnonzero((bound == 2) & ~model.covered())[0])  # below the hem
        hip = int(np.flatnonzero((bound == 0) & model.covered())[0])
        upper_thigh = int(np.flatnonzero((bound == 1) & model.covered())[0])
        idx = np.array([shin, pelvis, hip, upper_thigh, n + waist, n + leg])
        w = skirt_row_weights(model, posed, idx, TrackerSettings(skirt=SkirtSettings(
            weight=0.7, waist_weight=0.2, pelvis_rim_weight=3.0, covered_body_weight=0.4)))
        np.testing.assert_array_equal(w, [1.0, 3.0, 0.4, 0.4, 0.2, 0.7])
        same = skirt_row_weights(model, posed, idx, TrackerSettings(skirt=SkirtSettings(
            weight=0.7, waist_weight=None, pelvis_rim_weight=1.0, covered_body_weight=None)))
        np.testing.assert_array_equal(same, [1.0, 1.0, 1.0, 1.0, 0.7, 0.7])

    def test_body_rows_weight_only_the_pelvis(self):
        model = skirted(capsule_model())
        posed = model.pose(walk_poses(model, 1)[0])
        settings = TrackerSettings(skirt=SkirtSettings(covered_body_weight=None))
        legs = np.flatnonzero(model.skin.influence_joints[:, 0] != 0)[:5]
        np.testing.assert_array_equal(skirt_row_weights(model, posed, legs, settings), np.ones(5))
        both = np.r_[legs, np.flatnonzero(model.skin.influence_joints[:, 0] == 0)[:2]]
        w = skirt_row_weights(model, posed, both,
                              replace(settings, skirt=replace(settings.skirt, pelvis_rim_weight=2.5)))
        np.testing.assert_array_equal(w, [1.0] * 5 + [2.5] * 2)
