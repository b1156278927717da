"""Role detection by names, hierarchy and geometry; bone maps; errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from drapecap.core.bvh.parse import read_bvh
from drapecap.core.rig.armature import ArmatureData
from drapecap.core.rig.bone_map import load_bone_map, save_bone_map
from drapecap.core.rig.errors import RigError
from drapecap.core.rig.roles import ROLES, check_bone_map, find_roles


def _rename(rigs, arm: ArmatureData, new: dict[str, str]) -> ArmatureData:
    bones = [(new.get(b.name, b.name), None if b.parent is None else new.get(b.parent, b.parent),
              b.head, b.tail) for b in arm.bones.values()]
    return rigs.make_armature(bones, name=arm.name)


def _bvh_armature(rigs, path: Path) -> ArmatureData:
    """BVH joints as bones (head = joint, tail = first child / end site), in the file's Y-up axes."""
    bvh = read_bvh(path)
    pos = bvh.rest_positions()
    bones = []
    for j, name in enumerate(bvh.names):
        kids = bvh.children(j)
        tail = pos[kids[0]] if kids else pos[j] + bvh.end_sites.get(j, np.zeros(3))
        if np.linalg.norm(tail - pos[j]) < 1e-6:
            tail = pos[j] + [0.0, 0.5, 0.0]
        bones.append((name, None if bvh.parents[j] < 0 else bvh.names[bvh.parents[j]], pos[j], tail))
    return rigs.make_armature(bones, name=path.stem)


class TestFindRoles:
    def test_every_scheme(self, scheme_rig, scheme):
        arm, expected = scheme_rig(scheme)
        assert find_roles(arm) == expected

    def test_same_roles_whatever_the_object_transform(self, scheme_rig, scheme):
        # a Y-up import (rotated 90 deg about X), moved and scaled 0.01 like an FBX from Mixamo
        A = np.eye(4)
        A[:3, :3] = 0.01 * np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]])
        A[:3, 3] = [3.0, -2.0, 0.5]
        arm, expected = scheme_rig(scheme, matrix_world=A)
        assert find_roles(arm) == expected

    @pytest.mark.parametrize("file, thigh, shin, foot", [
        ("cmu_131_01.bvh", "LeftHip", "LeftKnee", "LeftAnkle"),
        ("xia_neutral_01_000.bvh", "LeftUpLeg", "LeftLeg", "LeftFoot"),
    ])
    def test_real_bvh_skeletons(self, rigs, shared_data, file, thigh, shin, foot):
        arm = _bvh_armature(rigs, shared_data / "mocap" / file)
        roles = find_roles(arm)
        assert roles["pelvis"] == "Hips"
        assert (roles["thigh.L"], roles["shin.L"], roles["foot.L"]) == (thigh, shin, foot)
        assert (roles["thigh.R"], roles["shin.R"], roles["foot.R"]) == tuple(n.replace("Left", "Right")
                                                                              for n in (thigh, shin, foot))

    def test_role_order(self, rigs, scheme_rig):
        arm, _ = scheme_rig("blender")
        assert tuple(find_roles(arm)) == ROLES

    def test_rig_without_legs_names_missing_roles(self, rigs):
        arm = rigs.make_armature([("pelvis", None, [0, 0, 1.0], [0, 0, 1.2]), ("spine", "pelvis", [0, 0, 1.2], [0, 0, 1.5])],
                            name="Torso")
        with pytest.raises(RigError) as e:
            find_roles(arm)
        msg = str(e.value)
        assert "armature 'Torso'" in msg
        for what in ("no left hip (thigh.L)", "no left knee (shin.L)", "no left ankle (foot.L)",
                     "no right hip (thigh.R)", "no right knee (shin.R)", "no right ankle (foot.R)"):
            assert what in msg
        assert "looked for shin.L/LeftLeg/calf_l/LeftKnee/lowerleg01.L/DEF-shin.L" in msg and "bones are: pelvis, spine" in msg

    def test_shin_not_below_thigh(self, rigs, scheme_rig):
        bones, _ = rigs.scheme_bones("blender")
        bones = [(n, "pelvis" if n == "shin.L" else p, h, t) for n, p, h, t in bones]
        with pytest.raises(RigError, match=r"no left knee \(shin.L\): candidates shin.L are not below 'thigh.L'"):
            find_roles(rigs.make_armature(bones))

    def test_leg_not_below_mapped_pelvis(self, rigs, scheme_rig):
        arm, _ = scheme_rig("blender")
        with pytest.raises(RigError, match=r"leg bone 'thigh.L' \(thigh.L\) is not below the pelvis 'spine'"):
            find_roles(arm, {"pelvis": "spine"})

    def test_mirrored_names_are_refused(self, rigs, scheme_rig):
        arm, _ = scheme_rig("blender")
        swap = {n: n.replace(".L", ".X").replace(".R", ".L").replace(".X", ".R") for n in arm.names}
        with pytest.raises(RigError, match=r"bones named left \(thigh.L, shin.L, foot.L\) are on the subject's "
                                           r"right side .* from the feet"):
            find_roles(_rename(rigs, arm, swap))

    def test_facing_from_knees_when_feet_point_down(self, rigs, scheme_rig):
        # feet straight down: only the knee bend tells the facing; mirrored names are still caught
        bones, _ = rigs.scheme_bones("blender")
        down = {"foot": (0.0, -0.05), "toe": (-0.05, -0.08)}
        bones = [(n, p, *(rigs.landmarks(n[-1])["ankle"] + [0, 0, dz] for dz in down[n[:-2]]))
                 if n[:-2] in down else (n, p, h, t) for n, p, h, t in bones]
        arm = rigs.make_armature(bones)
        assert find_roles(arm)["thigh.L"] == "thigh.L"
        swap = {n: n.replace(".L", ".X").replace(".R", ".L").replace(".X", ".R") for n in arm.names}
        with pytest.raises(RigError, match="from the knees"):
            find_roles(_rename(rigs, arm, swap))

    def test_arbitrary_names_with_a_bone_map(self, rigs, scheme_rig):
        arm, expected = scheme_rig("blender")
        new = {n: f"bone_{i:02d}" for i, n in enumerate(arm.names)}
        renamed = _rename(rigs, arm, new)
        with pytest.raises(RigError, match="no left hip"):
            find_roles(renamed)
        bone_map = {r: new[b] for r, b in expected.items()}
        assert find_roles(renamed, bone_map) == bone_map

    def test_json_bone_map_for_arbitrary_names(self, rigs, scheme_rig, tmp_path):
        arm, expected = scheme_rig("unreal")
        new = {n: f"Knochen {i}" for i, n in enumerate(arm.names)}
        save_bone_map(tmp_path / "map.json", {r: new[b] for r, b in expected.items()})
        assert find_roles(_rename(rigs, arm, new), load_bone_map(tmp_path / "map.json")) == \
            {r: new[b] for r, b in expected.items()}

    def test_partial_bone_map_fixes_only_its_roles(self, rigs, scheme_rig):
        arm, expected = scheme_rig("rigify")
        roles = find_roles(arm, {"thigh.L": "ORG-thigh.L"})
        assert roles["thigh.L"] == "ORG-thigh.L" and roles["shin.L"] == "ORG-shin.L" and roles["foot.L"] == "ORG-foot.L"
        assert roles["thigh.R"] == expected["thigh.R"]

    def test_bone_map_naming_missing_bone(self, rigs, scheme_rig):
        arm, _ = scheme_rig("mixamo")
        with pytest.raises(RigError, match=r"bone map: role 'shin.L' names bone 'LeftLeg', which armature "
                                           r"'mixamo_rig' does not have; bones are: mixamorig:Hips"):
            find_roles(arm, {"shin.L": "LeftLeg"})


class TestCheckBoneMap:
    def test_unknown_role(self, rigs, scheme_rig):
        arm, _ = scheme_rig("blender")
        with pytest.raises(RigError, match="map.json: unknown role 'knee.L'; roles are pelvis, thigh.L"):
            check_bone_map(arm, {"knee.L": "shin.L"}, source="map.json")

    def test_copy(self, rigs, scheme_rig):
        arm, expected = scheme_rig("blender")
        assert check_bone_map(arm, expected) == expected
