"""Bone maps as JSON files."""

from __future__ import annotations

import json

import pytest

from drapecap.core.rig.bone_map import load_bone_map, save_bone_map
from drapecap.core.rig.errors import RigError


class TestSaveBoneMap:
    def test_round_trip_in_role_order(self, tmp_path):
        m = {"foot.R": "rf", "pelvis": "p", "thigh.L": "lt"}
        save_bone_map(tmp_path / "m.json", m)
        assert list(json.loads((tmp_path / "m.json").read_text())) == ["pelvis", "thigh.L", "foot.R"]
        assert load_bone_map(tmp_path / "m.json") == m

    def test_unknown_role(self, tmp_path):
        with pytest.raises(RigError, match=r"unknown roles \['hip.L'\]"):
            save_bone_map(tmp_path / "m.json", {"hip.L": "x"})


class TestLoadBoneMap:
    def test_errors_name_file_and_field(self, tmp_path):
        p = tmp_path / "m.json"
        p.write_text('{"pelvis": "Hips", "knee.L": "x"}')
        with pytest.raises(RigError, match=r"m.json: knee.L: unknown role; roles are pelvis, thigh.L"):
            load_bone_map(p)
        p.write_text('{"pelvis": 3}')
        with pytest.raises(RigError, match=r"m.json: pelvis: bone name must be a non-empty string, got 3"):
            load_bone_map(p)
        p.write_text('["Hips"]')
        with pytest.raises(RigError, match="m.json: a bone map must be a JSON object"):
            load_bone_map(p)
        p.write_text('{"pelvis": ')
        with pytest.raises(RigError, match="m.json: not valid JSON"):
            load_bone_map(p)
        with pytest.raises(RigError, match="missing.json: cannot read bone map"):
            load_bone_map(tmp_path / "missing.json")
