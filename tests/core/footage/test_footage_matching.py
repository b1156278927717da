"""match_footage: exact, normalised, sole number, ambiguity, explicit override, require_all."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import pytest

from drapecap.core.footage import FootageError, match_footage, scan_footage_dir


def _paths(*names: str) -> list[Path]:
    return [Path("footage") / n for n in names]


class TestMatchFootageRealNames:
    def test_pose2sim_demo(self, shared_data: Path) -> None:
        videos = scan_footage_dir(shared_data / "real" / "pose2sim_demo_singleperson" / "videos")
        qca = (shared_data / "calibration" / "qualisys_pose2sim_demo.qca.txt").read_text()
        serials = re.findall(r'serial="([^"]+)"', qca)
        toml = tomllib.loads((shared_data / "calibration" / "pose2sim_Calib_scene.toml").read_text())
        toml_names = [v["name"] for v in toml.values() if isinstance(v, dict) and "name" in v]
        assert serials == ["cam01", "cam02", "cam03", "cam04"]
        assert toml_names == ["int_cam01_img", "int_cam02_img", "int_cam03_img", "int_cam04_img"]
        by_serial = match_footage(serials, videos)
        assert {c: p.name for c, p in by_serial.mapping.items()} == {f"cam0{i}": f"cam0{i}.mp4" for i in range(1, 5)}
        assert set(by_serial.methods.values()) == {"exact"}
        by_toml = match_footage(toml_names, videos)
        assert {c: p.name for c, p in by_toml.mapping.items()} == {
            f"int_cam0{i}_img": f"cam0{i}.mp4" for i in range(1, 5)}
        assert set(by_toml.methods.values()) == {"normalised"}
        assert by_toml.unmatched_cameras == [] and by_toml.unmatched_footage == []

    def test_anipose_names(self, shared_data: Path) -> None:
        toml = tomllib.loads((shared_data / "calibration" / "anipose_7cam_calibration.toml").read_text())
        names = [v["name"] for k, v in toml.items() if k.startswith("cam_")]
        assert names == ["cam088", "cam091", "cam581", "cam592", "cam593", "cam712", "cam746"]
        footage = _paths("cam088.mp4", "Cam_91.avi", "581", "camera-592.mov", "cam712.mkv", "cam746.mp4", "notes")
        match = match_footage(names, footage)
        assert {c: p.name for c, p in match.mapping.items()} == {
            "cam088": "cam088.mp4", "cam091": "Cam_91.avi", "cam581": "581", "cam592": "camera-592.mov",
            "cam712": "cam712.mkv", "cam746": "cam746.mp4"}
        assert match.methods == {"cam088": "exact", "cam091": "normalised", "cam581": "number",
                                 "cam592": "number", "cam712": "exact", "cam746": "exact"}
        assert match.unmatched_cameras == ["cam593"]
        assert match.reasons["cam593"] == "no footage named like 'cam593' (normalised 'cam593') or numbered 593"
        assert match.unmatched_footage == _paths("notes")

    def test_anipose_names_never_guessed_from_other_numbers(self) -> None:
        match = match_footage(["cam088", "cam091"], _paths("1.mp4", "2.mp4"))
        assert match.mapping == {} and match.unmatched_cameras == ["cam088", "cam091"]
        assert match.unmatched_footage == _paths("1.mp4", "2.mp4")

    def test_easymocap_numbers(self) -> None:
        names = [str(i) for i in range(1, 9)]
        match = match_footage(names, _paths(*(f"{i:02d}.mp4" for i in range(1, 9))))
        assert {c: p.name for c, p in match.mapping.items()} == {str(i): f"{i:02d}.mp4" for i in range(1, 9)}
        assert set(match.methods.values()) == {"normalised"}


class TestMatchFootageStages:
    def test_exact_beats_normalised(self) -> None:
        match = match_footage(["cam1"], _paths("cam01.mp4", "cam1.mp4"))
        assert match.mapping == {"cam1": Path("footage/cam1.mp4")} and match.methods == {"cam1": "exact"}
        assert match.unmatched_footage == _paths("cam01.mp4")

    def test_two_footage_with_the_same_number_is_ambiguous(self) -> None:
        match = match_footage(["Camera1", "Camera2"], _paths("view1.mp4", "depth1.mp4", "view2.mp4"))
        assert match.mapping == {"Camera2": Path("footage/view2.mp4")}
        assert match.unmatched_cameras == ["Camera1"]
        assert match.reasons["Camera1"] == "ambiguous: footage view1.mp4, depth1.mp4 all match by number (1)"
        assert match.unmatched_footage == _paths("view1.mp4", "depth1.mp4")

    def test_two_cameras_claiming_one_footage_is_ambiguous(self) -> None:
        match = match_footage(["left1", "right1"], _paths("1.mp4"))
        assert match.mapping == {}
        assert match.reasons["left1"] == "ambiguous: footage 1.mp4 matches by number (1) also camera(s) right1"
        assert match.reasons["right1"] == "ambiguous: footage 1.mp4 matches by number (1) also camera(s) left1"

    def test_ambiguity_at_a_strict_stage_is_not_resolved_by_a_looser_one(self) -> None:
        match = match_footage(["cam1"], _paths("cam01.mp4", "cam_1", "x1.avi"))
        assert match.mapping == {} and match.reasons["cam1"].startswith(
            "ambiguous: footage cam01.mp4, cam_1 all match by normalised ('cam1')")

    def test_accepts_scan_dict_and_strings(self) -> None:
        match = match_footage(("cam01",), {"cam01": "f/cam01.mp4"})
        assert match.mapping == {"cam01": Path("f/cam01.mp4")}


class TestMatchFootageExplicit:
    def test_explicit_overrides(self) -> None:
        match = match_footage(["cam01", "cam02", "cam03"], _paths("cam01.mp4", "cam02.mp4", "cam03.mp4"),
                              explicit={"cam01": "footage/cam03.mp4", "cam03": "elsewhere/side.mov"})
        assert match.mapping == {"cam01": Path("footage/cam03.mp4"), "cam02": Path("footage/cam02.mp4"),
                                 "cam03": Path("elsewhere/side.mov")}
        assert match.methods == {"cam01": "explicit", "cam02": "exact", "cam03": "explicit"}
        assert match.unmatched_footage == _paths("cam01.mp4")

    def test_explicit_path_spelled_differently_is_not_reused(self, tmp_path: Path) -> None:
        (tmp_path / "v").mkdir()
        footage = [tmp_path / "v" / "cam01.mp4", tmp_path / "v" / "cam02.mp4"]
        match = match_footage(["cam01", "cam02"], footage, explicit={"cam02": tmp_path / "v" / ".." / "v" / "cam01.mp4"})
        assert match.mapping == {"cam02": tmp_path / "v" / ".." / "v" / "cam01.mp4"}
        assert match.unmatched_cameras == ["cam01"] and match.unmatched_footage == [footage[1]]

    def test_unknown_camera(self) -> None:
        with pytest.raises(FootageError, match=r"names camera 'cam9', which is not in the calibration \(cam1, cam2\)"):
            match_footage(["cam1", "cam2"], [], explicit={"cam9": "a.mp4"})

    def test_same_footage_twice(self) -> None:
        with pytest.raises(FootageError, match=r"gives a\.mp4 to both cam1 and cam2"):
            match_footage(["cam1", "cam2"], [], explicit={"cam1": "a.mp4", "cam2": "a.mp4"})

    def test_duplicate_camera_names(self) -> None:
        with pytest.raises(FootageError, match=r"duplicate camera name\(s\) in the calibration: cam1"):
            match_footage(["cam1", "cam2", "cam1"], [])


class TestFootageMatchRequireAll:
    def test_returns_mapping_when_complete(self) -> None:
        match = match_footage(["cam01"], _paths("cam01.mp4"))
        assert match.require_all() == {"cam01": Path("footage/cam01.mp4")}

    def test_names_every_missing_camera(self) -> None:
        match = match_footage(["cam01", "cam02", "cam03", "cam04"], _paths("cam02.mp4", "a5.mp4", "b5.mp4"))
        with pytest.raises(FootageError) as info:
            match.require_all()
        message = str(info.value)
        assert message.startswith("3 camera(s) match no footage: cam01: no footage named like 'cam01'")
        for camera in ("cam01", "cam03", "cam04"):
            assert f"{camera}: no footage named like '{camera}'" in message
        assert "cam02:" not in message and message.endswith("(unused footage: a5.mp4, b5.mp4)")
