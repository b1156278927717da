"""core/tracker/leg_mirror: a thigh mirrored front / back about the vertical, the shank kept."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.kinematics.chain import Joint, KinematicChain
from drapecap.core.tracker.leg_mirror import leg_sides, mirrored_thigh, switched_sides, thigh_pitch

from ..kinematics.synthetic_chain import lower_body


def pose(chain: KinematicChain, root=(0.0,) * 6, **dofs: float) -> np.ndarray:
    """(P,) pose with the root twist and the named DoFs ("thigh_L_0" for "thigh.L:0")."""
    x = chain.rest_pose()
    x[:6] = root
    for name, value in dofs.items():
        joint, side, i = name.split("_")
        x[chain.layout.index(f"{joint}.{side}:{i}")] = value
    return x


def shank(chain: KinematicChain, x: np.ndarray, side: str = "L") -> np.ndarray:
    p = chain.forward(x).joint_positions
    d = p[chain.joint_index(f"foot.{side}")] - p[chain.joint_index(f"shin.{side}")]
    return d / np.linalg.norm(d)


def angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.rad2deg(np.arccos(np.clip(a @ b, -1.0, 1.0))))


TURNED = (0.1, -0.15, 1.2, 0.3, -0.2, 0.05)  # the subject turned by about 70 deg, tilted, moved


class TestThighPitch:
    def test_convention(self):
        # synthetic rig: hip flexion about world +X; positive swings the knee to +Y (behind: the subject faces -Y)
        chain, _ = lower_body()
        for flexion in (-0.7, -0.25, 0.0, 0.4):
            assert thigh_pitch(chain, chain.forward(pose(chain, thigh_L_0=flexion)), "L") == pytest.approx(flexion)

    def test_measured_from_the_vertical_about_the_hip_axis(self):
        # turned about the vertical: the same pitch; the pelvis tilted forward by 0.1 about x: 0.1 more, whatever
        # the abduction (the thigh is projected onto the plane normal to the flexion axis)
        chain, _ = lower_body()
        heading = pose(chain, (0.0, 0.0, 1.2, 0.3, -0.2, 0.0), thigh_L_0=-0.3, thigh_L_1=0.2)
        tilted = pose(chain, (0.1, 0.0, 0.0, 0.0, 0.0, 0.0), thigh_L_0=-0.3, thigh_L_1=0.2)
        assert thigh_pitch(chain, chain.forward(heading), "L") == pytest.approx(-0.3, abs=1e-12)
        assert thigh_pitch(chain, chain.forward(tilted), "L") == pytest.approx(-0.2, abs=1e-12)


class TestMirroredThigh:
    def test_pins_the_flexions_of_a_leg_in_its_plane(self):
        chain, _ = lower_body()
        y = mirrored_thigh(chain, pose(chain, thigh_L_0=-0.25, shin_L_0=0.6), "L")
        np.testing.assert_allclose(y, pose(chain, thigh_L_0=0.25, shin_L_0=0.1), atol=1e-12)

    def test_pitch_negated_and_shank_kept_with_the_subject_turned(self):
        chain, _ = lower_body()
        x = pose(chain, TURNED, thigh_L_0=-0.4, shin_L_0=0.9, thigh_R_0=0.2, shin_R_0=0.3)
        y = mirrored_thigh(chain, x, "L")
        assert thigh_pitch(chain, chain.forward(y), "L") == pytest.approx(-thigh_pitch(chain, chain.forward(x), "L"),
                                                                          abs=1e-12)
        assert angle_deg(shank(chain, x), shank(chain, y)) < 1e-6
        changed = np.flatnonzero(np.abs(y - x) > 0)
        assert [chain.layout.names[i] for i in changed] == ["thigh.L:0", "shin.L:0"]

    def test_mirrored_twice_is_the_pose(self):
        chain, _ = lower_body()
        x = pose(chain, TURNED, thigh_R_0=-0.35, shin_R_0=1.1)
        np.testing.assert_allclose(mirrored_thigh(chain, mirrored_thigh(chain, x, "R"), "R"), x, atol=1e-12)

    def test_abducted_thigh_pitch_exact_shank_close(self):
        # the knee's axis leaves the hip's flexion plane: the shank is kept only approximately
        chain, _ = lower_body()
        x = pose(chain, TURNED, thigh_L_0=-0.3, thigh_L_1=0.15, shin_L_0=0.7)
        y = mirrored_thigh(chain, x, "L")
        assert thigh_pitch(chain, chain.forward(y), "L") == pytest.approx(-thigh_pitch(chain, chain.forward(x), "L"),
                                                                          abs=1e-12)
        assert angle_deg(shank(chain, x), shank(chain, y)) < 5.0

    def test_rig_whose_flexion_dof_turns_the_other_way(self):
        # hip flexion about -X (positive lifts the thigh forward), knee about -X with negative limits
        down = np.array([0.0, 0.0, -1.0])
        hip = np.array([0.1, 0.0, 0.9])
        joints = [Joint("pelvis", None, [0.0, 0.0, 1.0]),
                  Joint("thigh.L", "pelvis", hip, [[-1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]]),
                  Joint("shin.L", "thigh.L", hip + 0.4 * down, [[-1.0, 0, 0]], [[-2.6, 0.0]]),
                  Joint("foot.L", "shin.L", hip + 0.8 * down, [[1.0, 0, 0]])]
        chain = KinematicChain(joints)
        x = pose(chain, thigh_L_0=0.2, shin_L_0=-0.6)
        y = mirrored_thigh(chain, x, "L")
        np.testing.assert_allclose(y, pose(chain, thigh_L_0=-0.2, shin_L_0=-0.2), atol=1e-12)
        assert thigh_pitch(chain, chain.forward(y), "L") == pytest.approx(-thigh_pitch(chain, chain.forward(x), "L"))

    def test_clamped_to_the_limits(self):
        # mirroring a thigh 0.5 forward with the shank 0.3 behind needs the knee at -0.2: clamped to 0
        chain, _ = lower_body()
        y = mirrored_thigh(chain, pose(chain, thigh_L_0=-0.5, shin_L_0=0.8), "L")
        lo, hi = chain.joints[chain.joint_index("shin.L")].limits[0]
        assert lo <= y[chain.layout.index("shin.L:0")] <= hi
        assert y[chain.layout.index("thigh.L:0")] == pytest.approx(0.5)


class TestSwitchedSides:
    def test_sign_of_the_pitch(self):
        chain, _ = lower_body()
        x = pose(chain, TURNED, thigh_L_0=-0.3, thigh_R_0=0.1)
        assert switched_sides(chain, x, mirrored_thigh(chain, x, "L"), "L")
        assert not switched_sides(chain, x, mirrored_thigh(chain, x, "L"), "R")
        assert not switched_sides(chain, x, pose(chain, TURNED, thigh_L_0=-0.05, thigh_R_0=0.1), "L")  # same side


class TestLegSides:
    def test_both_legs_in_order(self):
        assert leg_sides(lower_body()[0]) == ["L", "R"]

    def test_only_complete_legs(self):
        assert leg_sides(lower_body(sides=("R",))[0]) == ["R"]
        no_feet = KinematicChain([j for j in lower_body()[0].joints if not j.name.startswith("foot")])
        assert leg_sides(no_feet) == []
