"""core/tracker/model.py: the tracked subject's body model."""

from __future__ import annotations

import numpy as np

from drapecap.core.kinematics.skinning import Skin
from drapecap.core.tracker.model import BodyModel

from .capsule_scene import capsule_model, capsule_only, skirted


class TestRootBound:
    def test_vertices_bound_to_the_pelvis(self):
        model = capsule_model()  # one joint per vertex: the pelvis tube's vertices and no others
        np.testing.assert_array_equal(model.root_bound, model.skin.influence_joints[:, 0] == 0)
        assert 0 < model.root_bound.sum() < model.skin.n_vertices

    def test_blended_vertices_count_by_their_larger_weight(self):
        chain = capsule_model().chain
        W = np.zeros((3, chain.n_joints))
        W[0, 0], W[0, 1] = 0.6, 0.4  # mostly pelvis
        W[1, 0], W[1, 1] = 0.4, 0.6  # mostly thigh
        W[2, 0], W[2, 4] = 0.5, 0.5  # half: counted with the pelvis
        skin = Skin(chain, np.zeros((3, 3)), W)
        model = BodyModel(skin=skin, faces=np.array([[0, 1, 2]]), bone_of_joint={n: n for n in chain.names})
        np.testing.assert_array_equal(model.root_bound, [True, False, True])


class TestCovered:
    def test_the_skirt_covers_hips_and_upper_thighs(self):
        model = skirted(capsule_model())  # waistband at 0.95 m, hem 0.5 m below it
        z = model.skin.rest_vertices[:, 2]
        covered = model.covered()
        assert covered.any() and not covered[(z > 0.96) | (z < 0.44)].any()
        assert covered[(z < 0.9) & (z > 0.5)].all()  # the skirt draped on the rest pose hangs around them
        assert not capsule_only(model).covered().any()

    def test_outside_the_tube_is_not_covered(self):
        model = skirted(capsule_model())
        skirt = model.skirt
        rest = skirt.grid.place(skirt.pelvis_rest)
        ring = rest[4]
        centre = ring.mean(axis=0)
        out = centre + 1.3 * (ring[0] - centre)  # beyond the ring, at its height: a hand beside the hip
        inside = centre + 0.7 * (ring[0] - centre)
        np.testing.assert_array_equal(skirt.covers(np.array([out, inside, centre + [0, 0, 0.1]])),
                                      [False, True, True])
