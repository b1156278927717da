"""core/tracker/model.py: the tracked subject's body model."""

from __future__ import annotations

import numpy as np

from drapecap.core.kinematics.skinning import Skin
from drapecap.core.tracker.model import BodyModel

from .capsule_scene import capsule_model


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
