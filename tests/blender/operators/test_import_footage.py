"""operators/import_footage.py on the real Pose2Sim demo footage and on bad input."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")
import cv2  # noqa: E402

from ..conftest import scene_snapshot  # noqa: E402


def import_pose2sim_demo_cameras(shared_data):
    calib = shared_data / "real" / "pose2sim_demo_singleperson" / "calibration" / "Calib.qca.txt"
    assert bpy.ops.drapecap.import_cameras(filepath=str(calib)) == {"FINISHED"}


def write_sequence(folder, n, size=(64, 48)):
    folder.mkdir(parents=True)
    for i in range(1, n + 1):
        img = np.full((size[1], size[0], 3), i * 10 % 256, np.uint8)
        cv2.imwrite(str(folder / f"{i:06d}.png"), img)


class TestImportFootage:
    def test_pose2sim_demo(self, scene, shared_data, capsys):
        import_pose2sim_demo_cameras(shared_data)
        videos = shared_data / "real" / "pose2sim_demo_singleperson" / "videos"
        assert bpy.ops.drapecap.import_footage(directory=str(videos)) == {"FINISHED"}
        cams = [o for o in scene.objects if o.type == "CAMERA"]
        assert len(cams) == 4
        for obj in cams:
            bgs = [b for b in obj.data.background_images if b.source == "MOVIE_CLIP"]
            assert len(bgs) == 1 and bgs[0].clip is not None
            assert bgs[0].clip.filepath.endswith(f"{obj.name}.mp4")
            assert obj.data.show_background_images
        assert (scene.frame_start, scene.frame_end) == (1, 100)
        assert scene.render.fps / scene.render.fps_base == pytest.approx(60.0, rel=1e-3)
        out = capsys.readouterr()
        text = out.out + out.err
        assert "1080x1920" in text and "1088x1920" in text, text

    def test_offsets_and_explicit_mapping(self, scene, shared_data, tmp_path):
        import_pose2sim_demo_cameras(shared_data)
        videos = shared_data / "real" / "pose2sim_demo_singleperson" / "videos"
        renamed = tmp_path / "renamed"
        renamed.mkdir()
        for i, cam in enumerate(["cam01", "cam02", "cam03", "cam04"]):
            shutil.copy(videos / f"{cam}.mp4", renamed / f"view_{'abcd'[i]}.mp4")
        mapping = {cam: str(renamed / f"view_{'abcd'[i]}.mp4") for i, cam in enumerate(["cam01", "cam02", "cam03", "cam04"])}
        import json

        result = bpy.ops.drapecap.import_footage(mapping=json.dumps(mapping), offsets=json.dumps({"cam02": 5}))
        assert result == {"FINISHED"}
        assert bpy.data.objects["cam02"]["drapecap_offset"] == 5
        assert bpy.data.objects["cam02"].data.background_images[0].clip.frame_start == -4
        assert scene.frame_end == 95  # the shortest camera after its offset

    def test_image_sequences(self, scene, shared_data, tmp_path):
        import_pose2sim_demo_cameras(shared_data)
        for cam in ["cam01", "cam02", "cam03", "cam04"]:
            write_sequence(tmp_path / cam, 12)
        assert bpy.ops.drapecap.import_footage(directory=str(tmp_path)) == {"FINISHED"}
        assert (scene.frame_start, scene.frame_end) == (1, 12)


class TestImportFootageBadInput:
    def test_camera_without_footage(self, scene, shared_data, tmp_path):
        import_pose2sim_demo_cameras(shared_data)
        for cam in ["cam01", "cam02", "cam03"]:
            write_sequence(tmp_path / cam, 3)
        before = scene_snapshot()
        with pytest.raises(RuntimeError, match="cam04"):
            bpy.ops.drapecap.import_footage(directory=str(tmp_path))
        assert scene_snapshot() == before

    def test_undecodable_video(self, scene, shared_data, tmp_path):
        import_pose2sim_demo_cameras(shared_data)
        videos = shared_data / "real" / "pose2sim_demo_singleperson" / "videos"
        for cam in ["cam01", "cam02", "cam03"]:
            shutil.copy(videos / f"{cam}.mp4", tmp_path / f"{cam}.mp4")
        (tmp_path / "cam04.mp4").write_bytes(b"not a video at all" * 100)
        before = scene_snapshot()
        with pytest.raises(RuntimeError, match="cam04.mp4"):
            bpy.ops.drapecap.import_footage(directory=str(tmp_path))
        assert scene_snapshot() == before

    def test_missing_folder(self, scene, shared_data, tmp_path):
        import_pose2sim_demo_cameras(shared_data)
        before = scene_snapshot()
        with pytest.raises(RuntimeError, match="does_not_exist"):
            bpy.ops.drapecap.import_footage(directory=str(tmp_path / "does_not_exist"))
        assert scene_snapshot() == before

    def test_missing_explicit_file(self, scene, shared_data, tmp_path):
        import_pose2sim_demo_cameras(shared_data)
        import json

        before = scene_snapshot()
        mapping = {c: str(tmp_path / f"{c}.mp4") for c in ["cam01", "cam02", "cam03", "cam04"]}
        with pytest.raises(RuntimeError, match=r"cam0\d\.mp4"):
            bpy.ops.drapecap.import_footage(mapping=json.dumps(mapping))
        assert scene_snapshot() == before

    def test_no_cameras(self, scene, tmp_path):
        before = scene_snapshot()
        with pytest.raises(RuntimeError, match="no DrapeCap cameras"):
            bpy.ops.drapecap.import_footage(directory=str(tmp_path))
        assert scene_snapshot() == before
