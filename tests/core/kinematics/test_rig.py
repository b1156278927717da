"""Bones (world rest matrices) to a chain and back to Blender matrix_basis."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.kinematics.chain import KinematicsError
from drapecap.core.kinematics.rig import BoneRest, bone_basis_matrices, chain_from_bones


def bone(name, parent, head, x, y, scale=1.0) -> BoneRest:
    x, y = np.asarray(x, float), np.asarray(y, float)
    M = np.eye(4)
    M[:3, :3] = scale * np.stack([x, y, np.cross(x, y)], axis=1)
    M[:3, 3] = head
    return BoneRest(name, parent, M)


def leg_bones() -> list[BoneRest]:
    """Blender-like: pelvis bone points up, leg bones down (local y along the bone), local x = world x."""
    down = [0, 0, -1.0]
    return [
        bone("pelvis", None, [0, 0, 1.0], [1, 0, 0], [0, 0, 1.0]),
        bone("thigh.L", "pelvis", [0.1, 0, 0.9], [1, 0, 0], down, scale=2.0),  # scale is ignored
        bone("shin.L", "thigh.L", [0.1, 0, 0.5], [1, 0, 0], down),
        bone("foot.L", "shin.L", [0.1, 0, 0.1], [1, 0, 0], [0, -1.0, 0]),
    ]


DOFS = {"thigh.L": "XYZ", "shin.L": "X", "foot.L": "XZ"}


class TestChainFromBones:
    def test_axes_from_bone_local_axes(self):
        chain = chain_from_bones(leg_bones(), DOFS, {"shin.L": [(0.0, 2.6)]})
        assert chain.layout.names[6:] == ["thigh.L:0", "thigh.L:1", "thigh.L:2", "shin.L:0", "foot.L:0", "foot.L:1"]
        np.testing.assert_allclose(chain.dof_axes, [[1, 0, 0], [0, 0, -1], [0, 1, 0], [1, 0, 0], [1, 0, 0], [0, 0, -1]],
                                   atol=1e-15)
        np.testing.assert_allclose(chain.rest_positions[2], [0.1, 0, 0.5])
        np.testing.assert_array_equal(chain.limits[3], [0.0, 2.6])

    def test_bad_tables(self):
        with pytest.raises(KinematicsError, match="bone 'knee' .* not among the bones"):
            chain_from_bones(leg_bones(), {"knee": "X"})
        with pytest.raises(KinematicsError, match="bone 'shin.L': DoF axes 'XX'"):
            chain_from_bones(leg_bones(), {"shin.L": "XX"})
        skew = leg_bones()
        skew[2] = BoneRest("shin.L", "thigh.L", np.diag([1.0, 1.0, -1.0, 1.0]))
        with pytest.raises(KinematicsError, match="bone 'shin.L': rest matrix axes"):
            chain_from_bones(skew, DOFS)


class TestBoneBasisMatrices:
    def test_knee_flexion_is_local_x_rotation(self):
        bones = leg_bones()
        chain = chain_from_bones(bones, DOFS)
        x = chain.rest_pose()
        x[chain.layout.index("shin.L:0")] = np.pi / 2
        basis = bone_basis_matrices(chain, chain.forward(x), bones)
        np.testing.assert_allclose(basis["shin.L"], [[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]],
                                   atol=1e-15)
        for name in ("pelvis", "thigh.L", "foot.L"):
            np.testing.assert_allclose(basis[name], np.eye(4), atol=1e-15)

    def test_blender_composition_reproduces_the_pose(self):
        bones = leg_bones()
        chain = chain_from_bones(bones, DOFS)
        rng = np.random.default_rng(0)
        x = np.r_[rng.normal(scale=0.5, size=6), rng.normal(scale=0.5, size=chain.n_dofs)]
        fk = chain.forward(x)
        basis = bone_basis_matrices(chain, fk, bones)
        rest = {b.name: b.matrix / np.r_[np.linalg.norm(b.matrix[:3, :3], axis=0), 1.0] for b in bones}
        posed = {}
        for b in bones:  # parents first in this list
            if b.parent is None:
                posed[b.name] = rest[b.name] @ basis[b.name]
            else:
                posed[b.name] = posed[b.parent] @ np.linalg.inv(rest[b.parent]) @ rest[b.name] @ basis[b.name]
            G = fk.joint_transforms[chain.joint_index(b.name)]
            np.testing.assert_allclose(posed[b.name], G @ rest[b.name], atol=1e-12)
