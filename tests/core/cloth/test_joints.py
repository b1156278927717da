"""core/cloth/joints.py: the joint each skirt particle hangs from (paper §4)."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.cloth.joints import hanging_bones
from drapecap.core.cloth.skirt import drape_skirt

PELVIS = 7  # any bone index for the waistband


class TestHangingBones:
    def test_raised_leg_carries_the_front(self, skirt, legs_in_pose) -> None:
        legs = legs_in_pose("left_leg_raised_60")
        r = drape_skirt(skirt, legs.pelvis, legs.body)
        bones = hanging_bones(r, legs.body, legs.bones, waist_bone=PELVIS)
        assert np.all(bones[0] == PELVIS)
        # particles resting on the raised left thigh and those hanging below it belong to leg 0
        contact = r.fixed.copy()
        contact[0] = False
        assert contact[:, 1:6].any()
        assert np.all(bones[:, 1:6][contact[:, 1:6]] == 0)
        below = np.arange(20)[:, None] > np.argmax(contact, axis=0)[None, :]
        assert np.all(bones[:, 1:6][below[:, 1:6]] == 0)
        # the back of the skirt hangs from the waistband
        assert np.all(bones[:, 22:27] == PELVIS)

    def test_apart_legs_split_left_and_right(self, skirt, legs_in_pose) -> None:
        legs = legs_in_pose("legs_apart")
        r = drape_skirt(skirt, legs.pelvis, legs.body)
        bones = hanging_bones(r, legs.body, legs.bones, waist_bone=PELVIS)
        assert np.all(bones[-1, 11:14] == 0)  # left side (+X, column 12)
        assert np.all(bones[-1, 35:38] == 1)  # right side (-X, column 36)

    def test_vertex_bones_must_match_the_body(self, skirt, legs_in_pose) -> None:
        legs = legs_in_pose("standing")
        r = drape_skirt(skirt, legs.pelvis, legs.body)
        with pytest.raises(ValueError, match="vertex_bones has shape"):
            hanging_bones(r, legs.body, legs.bones[:-1])
