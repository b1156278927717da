"""Body frame (up, forward, left) from rest geometry."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.kinematics.twist import exp_so3
from drapecap.core.rig.errors import RigError
from drapecap.core.rig.frame import body_frame, toe_point


class TestBodyFrame:
    def test_blender_axes(self, scheme_rig, scheme):
        arm, roles = scheme_rig(scheme)
        f = body_frame(arm, roles)
        np.testing.assert_allclose([f.up, f.forward, f.left], [[0, 0, 1], [0, -1, 0], [1, 0, 0]], atol=1e-12)
        assert f.source == "feet"

    def test_rotated_object(self, scheme_rig):
        A = np.eye(4)
        A[:3, :3] = exp_so3([0.4, -1.0, 2.0])
        arm, roles = scheme_rig("mixamo", matrix_world=A)
        f = body_frame(arm, roles)
        np.testing.assert_allclose([f.up, f.forward, f.left], (A[:3, :3] @ np.array([[0, 0, 1], [0, -1, 0], [1, 0, 0]]).T).T,
                                   atol=1e-12)

    def test_names_only_when_nothing_else(self, rigs):
        bones = [("pelvis", None, [0, 0, 1.0], [0, 0, 1.2])]
        for s, x in (("L", 0.1), ("R", -0.1)):
            bones += [(f"thigh.{s}", "pelvis", [x, 0, 0.9], [x, 0, 0.5]), (f"shin.{s}", f"thigh.{s}", [x, 0, 0.5], [x, 0, 0.1]),
                      (f"foot.{s}", f"shin.{s}", [x, 0, 0.1], [x, 0, 0.0])]
        arm = rigs.make_armature(bones)
        f = body_frame(arm, {b[0]: b[0] for b in bones})
        assert f.source == "names"
        np.testing.assert_allclose(f.forward, [0, -1, 0], atol=1e-12)

    def test_no_leg_height(self, rigs):
        bones = [("pelvis", None, [0, 0, 1.0], [0, 0, 1.2])]
        for s, x in (("L", 0.1), ("R", -0.1)):
            bones += [(f"thigh.{s}", "pelvis", [x, 0, 0.1], [x, 0.4, 0.1]), (f"shin.{s}", f"thigh.{s}", [x, 0.4, 0.1], [x, 0.8, 0.1]),
                      (f"foot.{s}", f"shin.{s}", [x, 0, 0.1], [x, 0.1, 0.0])]
        with pytest.raises(RigError, match="the hips are not above the ankles"):
            body_frame(rigs.make_armature(bones, name="Flat"), {b[0]: b[0] for b in bones})


class TestToePoint:
    def test_farthest_descendant(self, scheme_rig):
        arm, roles = scheme_rig("blender")
        np.testing.assert_allclose(toe_point(arm, "foot.L", np.array([0, 0, 1.0])), [0.1, -0.2, 0.01])
