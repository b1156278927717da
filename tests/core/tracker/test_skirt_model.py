"""core/tracker/skirt_model.py: the skirt draped on a pose, bound to the joints it hangs from (paper §4)."""

from __future__ import annotations

import numpy as np

from drapecap.core.cloth import Wind
from drapecap.core.tracker.skirt_model import ClothState

from .capsule_scene import capsule_model, ring_cameras, skirted, walk_poses


class TestSkirtModelDrape:
    def test_particles_follow_the_joints_they_hang_from(self):
        model = skirted(capsule_model())
        x = walk_poses(model, 1)[0]
        posed = model.pose(x)
        skin, joints = posed.skirt.skin, posed.skirt.joints
        np.testing.assert_allclose(skin.pose_points(posed.fk), posed.skirt.points, atol=1e-9)
        names = [model.chain.joints[j].name for j in np.unique(joints)]
        assert "pelvis" in names and any(n.startswith("thigh") for n in names)
        # bending a knee moves no particle hanging from the pelvis
        y = x.copy()
        y[model.chain.layout.index("shin.L:0")] += 0.3
        moved = np.linalg.norm(skin.pose_points(model.chain.forward(y)) - posed.skirt.points, axis=1)
        assert np.all(moved[joints == model.chain.joint_index("pelvis")] < 1e-12)

    def test_warm_start_and_cache(self):
        model = skirted(capsule_model())
        x = walk_poses(model, 1)[0]
        a = model.pose(x)
        assert model.pose(x) is a  # same pose, same state: remembered
        b = model.pose(x, a.cloth)
        assert b is not a and b.skirt.result.iterations <= a.skirt.result.iterations


    def test_collision_body_kept_for_the_same_body(self):
        model = skirted(capsule_model())
        fk, V = model.posed(walk_poses(model, 1)[0])
        body = model.skirt.collision_body(V)
        assert model.skirt.collision_body(V.copy()) is body  # the wind trials of one pose
        moved = V.copy()
        moved[0, 2] += 0.01
        other = model.skirt.collision_body(moved)
        assert other is not body and np.array_equal(other.V, moved)

    def test_masks_of_wind_trials_on_one_pose(self):
        # the body's part of the mask is kept per pose: a wind trial re-drapes only the skirt
        model = skirted(capsule_model())
        cam = ring_cameras()[0]
        x = walk_poses(model, 1)[0]
        calm = model.pose(x)
        windy = model.pose(x, ClothState(wind=Wind(direction=np.array([0.0, 1.0, 0.0]), force_deg=25.0)))
        assert windy.fk is calm.fk  # the same pose is skinned once
        for posed in (calm, windy):
            np.testing.assert_array_equal(model.mask(posed, cam), model.renderer.render_mask(posed.vertices, cam))
        assert (model.mask(calm, cam) ^ model.mask(windy, cam)).sum() > 20
        y = x.copy()
        y[model.chain.layout.index("shin.L:0")] += 0.4  # another pose: its own body mask
        bent = model.pose(y)
        np.testing.assert_array_equal(model.mask(bent, cam), model.renderer.render_mask(bent.vertices, cam))
