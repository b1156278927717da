"""take.toml: round trip, pinned layout, clear errors."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from drapecap.core.take import CameraFootage, TakeError, TakeManifest, TakeTruth, dumps_manifest, read_manifest


def manifest() -> TakeManifest:
    return TakeManifest(
        name="walk", fps=60.0, frame_start=1, frame_end=4, calibration="calibration.toml",
        subject="subject.blend", armature="armature", body="body", skirt="skirt",
        cameras={"cam_01": CameraFootage("footage/cam_01/{frame:06d}.png", "background/cam_01.png")},
        truth=TakeTruth(blend="truth/truth.blend", angles="truth/angles.csv"),
        synthetic={"motion": "walk", "seed": 7, "corrupt_frames": [2, 3]},
    )


class TestDumpsManifest:
    def test_document_layout(self):
        doc = tomllib.loads(dumps_manifest(manifest()))
        assert doc["format"] == "drapecap-take" and doc["version"] == 1
        assert doc["take"]["frame_end"] == 4 and doc["take"]["fps"] == 60.0
        assert doc["cameras"]["cam_01"]["footage"] == "footage/cam_01/{frame:06d}.png"
        assert doc["truth"] == {"blend": "truth/truth.blend", "angles": "truth/angles.csv"}
        assert doc["synthetic"]["corrupt_frames"] == [2, 3]


class TestReadManifest:
    def test_round_trip(self, tmp_path: Path):
        (tmp_path / "take.toml").write_text(dumps_manifest(manifest()))
        m = read_manifest(tmp_path)
        assert m == manifest()
        assert list(m.frames) == [1, 2, 3, 4]
        assert m.footage_path(tmp_path, "cam_01", 3) == tmp_path / "footage/cam_01/000003.png"

    def test_missing_file_says_incomplete(self, tmp_path: Path):
        with pytest.raises(TakeError, match="take.toml.*not found"):
            read_manifest(tmp_path)

    def test_missing_field_named(self, tmp_path: Path):
        text = dumps_manifest(manifest()).replace('armature = "armature"\n', "")
        (tmp_path / "take.toml").write_text(text)
        with pytest.raises(TakeError, match=r"take.toml: objects.armature: missing"):
            read_manifest(tmp_path)

    def test_wrong_type_named(self, tmp_path: Path):
        (tmp_path / "take.toml").write_text(dumps_manifest(manifest()).replace("frame_end = 4", 'frame_end = "4"'))
        with pytest.raises(TakeError, match="take.frame_end"):
            read_manifest(tmp_path)

    def test_pattern_without_frame_field(self, tmp_path: Path):
        (tmp_path / "take.toml").write_text(dumps_manifest(manifest()).replace("{frame:06d}", "x"))
        with pytest.raises(TakeError, match="cameras.cam_01.footage"):
            read_manifest(tmp_path)

    def test_unknown_camera(self, tmp_path: Path):
        with pytest.raises(KeyError, match="cam_09"):
            manifest().footage_path(tmp_path, "cam_09", 1)
