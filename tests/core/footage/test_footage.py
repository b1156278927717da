"""Footage: multi-camera reading with offsets, frame counts, fps / size consistency warnings."""

from __future__ import annotations

import tomllib
import warnings
from pathlib import Path

import cv2
import numpy as np
import pytest

from drapecap.core.camera import Camera
from drapecap.core.footage import (Footage, FootageError, FootageWarning, VideoSource, match_footage,
                                   scan_footage_dir)
from drapecap.core.footage.footage import rates_agree


def _camera(name: str, size: tuple[int, int]) -> Camera:
    return Camera(name, np.diag([100.0, 100.0, 1.0]), np.zeros(0), np.eye(3), np.zeros(3), size)


class TestRatesAgree:
    def test_tolerance_is_relative(self) -> None:
        assert rates_agree([]) and rates_agree([60.0]) and rates_agree([59.999, 60.0])
        assert rates_agree([30000 / 1001, 29.97]) and not rates_agree([59.94, 60.0])
        assert not rates_agree([29.97, 30.0]) and not rates_agree([25, 30])


class TestFootageRead:
    def test_read_applies_each_offset(self, make_video, frame_number) -> None:
        a, b = make_video("a.avi", 20), make_video("b.avi", 12)
        with Footage({"a": VideoSource(a, offset=4), "b": VideoSource(b)}) as footage:
            assert frame_number(footage.read("a", 1)) == 4 and frame_number(footage.read("b", 1)) == 0
            assert footage.frame_count == 12
            assert footage.take_frame_range == (1, 12)  # a: 1..16, b: 1..12
            assert footage.camera_names == ["a", "b"] and "a" in footage and len(footage) == 2
            assert footage["b"].frame_count == 12 and list(footage) == ["a", "b"]
            assert footage.fps == pytest.approx(25.0) and footage.warnings == []

    def test_unknown_camera(self, make_video) -> None:
        footage = Footage({"a": VideoSource(make_video("a.avi", 3))})
        with pytest.raises(FootageError, match=r"no footage for camera 'z' \(footage cameras: a\)"):
            footage.read("z", 1)

    def test_empty(self) -> None:
        with pytest.raises(FootageError, match=r"mapping is empty"):
            Footage({})


class TestFootageChecks:
    def test_fps_mismatch_warns(self, make_video) -> None:
        sources = {"a": VideoSource(make_video("a.avi", 3, fps=25)), "b": VideoSource(make_video("b.avi", 3, fps=30))}
        with pytest.warns(FootageWarning, match=r"footage frame rates differ: a 25, b 30 fps"):
            footage = Footage(sources)
        assert footage.fps is None and len(footage.warnings) == 1

    def test_size_mismatch_warns_with_both_sizes(self, make_video) -> None:
        sources = {"a": VideoSource(make_video("a.avi", 3)), "b": VideoSource(make_video("b.avi", 3)),
                   "c": VideoSource(make_video("c.avi", 3))}
        cameras = [_camera("a", (160, 64)), _camera("b", (168, 64)), _camera("c", (64, 160))]
        with pytest.warns(FootageWarning) as record:
            footage = Footage(sources, cameras)
        messages = [str(w.message) for w in record]
        assert messages == footage.warnings and len(messages) == 2
        assert messages[0].startswith("camera b: footage ") and messages[0].endswith(
            "b.avi is 160x64 but the calibration says 168x64")
        assert messages[1].endswith("c.avi is 160x64 but the calibration says 64x160 (rotated by 90 degrees?)")

    def test_consistent_footage_is_silent(self, make_video) -> None:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            Footage({"a": VideoSource(make_video("a.avi", 3))}, {"a": _camera("a", (160, 64))})


class TestFootageOpen:
    def test_opens_mapping_with_offsets(self, make_video, make_sequence, frame_number) -> None:
        paths = {"v": make_video("v.avi", 10), "s": make_sequence("s", range(1, 9), name="{:04d}.png")}
        footage = Footage.open(paths, offsets={"v": 2}, fps=25)
        assert frame_number(footage.read("v", 1)) == 2 and frame_number(footage.read("s", 1)) == 1
        assert footage["s"].fps == 25.0 and footage.take_frame_range == (1, 8)

    def test_failure_names_camera_and_file(self, make_video, tmp_path: Path) -> None:
        with pytest.raises(FootageError, match=r"camera b: .*missing\.mp4: footage does not exist"):
            Footage.open({"a": make_video("a.avi", 3), "b": tmp_path / "missing.mp4"})

    def test_offset_for_unknown_camera(self, make_video) -> None:
        with pytest.raises(FootageError, match=r"offsets given for camera\(s\) without footage: q"):
            Footage.open({"a": make_video("a.avi", 3)}, offsets={"q": 1})


class TestFootageRealPose2SimDemo:
    def test_matched_and_opened_against_the_calibration(self, shared_data: Path) -> None:
        toml = tomllib.loads((shared_data / "calibration" / "pose2sim_Calib_scene.toml").read_text())
        cameras = [Camera(v["name"], v["matrix"], v["distortions"], cv2.Rodrigues(np.array(v["rotation"]))[0],
                          v["translation"], tuple(v["size"])) for v in toml.values()
                   if isinstance(v, dict) and "matrix" in v]
        folder = shared_data / "real" / "pose2sim_demo_singleperson" / "videos"
        mapping = match_footage([c.name for c in cameras], scan_footage_dir(folder)).require_all()
        with pytest.warns(FootageWarning) as record:
            footage = Footage.open(mapping, cameras=cameras)
        assert [str(w.message).split(":")[0] for w in record] == ["camera int_cam01_img", "camera int_cam02_img"]
        assert all(str(w.message).endswith("is 1080x1920 but the calibration says 1088x1920") for w in record)
        assert footage.frame_count == 100 and footage.fps == pytest.approx(60.0)
        assert footage.take_frame_range == (1, 100)
        assert footage.read("int_cam03_img", 100).shape == (1920, 1088, 3)
        footage.close()
