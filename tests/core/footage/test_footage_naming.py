"""Name normalisation, sole number, footage key."""

from __future__ import annotations

from pathlib import Path

import pytest

from drapecap.core.footage import footage_key, normalise_name, sole_number


class TestNormaliseName:
    @pytest.mark.parametrize("name", ["cam01", "cam1", "Cam_1", "CAM-001", "int_cam01_img", "ext_cam1_img",
                                      "cam 1", "cam.01"])
    def test_spellings_of_cam1(self, name: str) -> None:
        assert normalise_name(name) == "cam1"

    def test_keeps_distinct_words_and_numbers(self) -> None:
        assert normalise_name("Camera1") == "camera1"
        assert normalise_name("cam088") == "cam88"
        assert normalise_name("01") == "1" and normalise_name("0") == "0"
        assert normalise_name("cam1_view02") == "cam1view2"

    def test_wrappers_dropped_only_while_a_name_remains(self) -> None:
        assert normalise_name("int_img") == "img" and normalise_name("img") == "img"
        assert normalise_name("int_int_cam2") == "cam2"


class TestSoleNumber:
    def test_values(self) -> None:
        assert sole_number("Camera1") == 1 and sole_number("cam088") == 88 and sole_number("01") == 1
        assert sole_number("int_cam03_img") == 3

    def test_none_without_or_with_several_numbers(self) -> None:
        assert sole_number("left") is None and sole_number("cam1_2023") is None


class TestFootageKey:
    def test_video_stem_folder_name(self) -> None:
        assert footage_key(Path("v/cam01.mp4")) == "cam01"
        assert footage_key(Path("v/Camera1.AVI")) == "Camera1"
        assert footage_key(Path("v/cam_1")) == "cam_1"
        assert footage_key("v/cam.v2") == "cam.v2"  # not a video extension: the whole name
