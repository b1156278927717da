"""Bone-name parsing: prefix, side, base word and segment index for every supported scheme."""

from __future__ import annotations

import pytest

from drapecap.core.rig.names import SHIN_WORDS, THIGH_WORDS, candidate_key, parse_bone_name, word_rank


class TestParseBoneName:
    @pytest.mark.parametrize("name, prefix, side, base, index", [
        ("thigh.L", "", "L", "thigh", (0, 0)),
        ("thigh_R", "", "R", "thigh", (0, 0)),
        ("thigh-L", "", "L", "thigh", (0, 0)),
        ("thigh.l", "", "L", "thigh", (0, 0)),
        ("Thigh L", "", "L", "thigh", (0, 0)),
        ("thigh_left", "", "L", "thigh", (0, 0)),
        ("L_Thigh", "", "L", "thigh", (0, 0)),
        ("right_thigh", "", "R", "thigh", (0, 0)),
        ("ThighRight", "", "R", "thigh", (0, 0)),
        ("LeftUpLeg", "", "L", "upleg", (0, 0)),
        ("mixamorig:RightLeg", "", "R", "leg", (0, 0)),
        ("mixamorig1:LeftFoot", "", "L", "foot", (0, 0)),
        ("DEF-thigh.L.001", "DEF", "L", "thigh", (1, 0)),
        ("ORG-shin.R", "ORG", "R", "shin", (0, 0)),
        ("MCH-thigh_ik.L", "MCH", "L", "thighik", (0, 0)),
        ("thigh.001.L", "", "L", "thigh", (1, 0)),
        ("LHipJoint", "", "L", "hipjoint", (0, 0)),
        ("LeftHip", "", "L", "hip", (0, 0)),
        ("RightAnkle", "", "R", "ankle", (0, 0)),
        ("upperleg02.L", "", "L", "upperleg", (0, 2)),
        ("calf_l", "", "L", "calf", (0, 0)),
        ("thigh_twist_01_r", "", "R", "thightwist", (0, 1)),
        ("Hips", "", None, "hips", (0, 0)),
        ("LowerBack", "", None, "lowerback", (0, 0)),
        ("Leg", "", None, "leg", (0, 0)),
        ("spine.001", "", None, "spine", (1, 0)),
    ])
    def test_schemes(self, name, prefix, side, base, index):
        p = parse_bone_name(name)
        assert (p.name, p.prefix, p.side, p.base, p.index) == (name, prefix, side, base, index)


class TestCandidateKey:
    def test_def_before_unprefixed_before_org_before_mch(self):
        names = ["MCH-thigh.L", "ORG-thigh.L", "thigh.L", "DEF-thigh.L.001", "DEF-thigh.L"]
        ranked = sorted(names, key=lambda n: candidate_key(parse_bone_name(n), THIGH_WORDS))
        assert ranked == ["DEF-thigh.L", "DEF-thigh.L.001", "thigh.L", "ORG-thigh.L", "MCH-thigh.L"]

    def test_word_rank(self):
        assert word_rank(parse_bone_name("LeftUpLeg"), THIGH_WORDS) == THIGH_WORDS.index("upleg")
        assert word_rank(parse_bone_name("LeftUpLeg"), SHIN_WORDS) is None
        # "thigh" beats CMU's "hip" when both exist
        assert word_rank(parse_bone_name("thigh.L"), THIGH_WORDS) < word_rank(parse_bone_name("LeftHip"), THIGH_WORDS)
