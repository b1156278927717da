"""to_rgb8: OpenCV BGR / BGRA / grey, uint8 / uint16 / float -> (H, W, 3) uint8 RGB."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from drapecap.core.footage import FootageError
from drapecap.core.footage.rgb8 import to_rgb8


class TestToRgb8:
    def test_bgr_uint8_swaps_channels(self) -> None:
        bgr = np.zeros((2, 3, 3), np.uint8)
        bgr[..., 0], bgr[..., 1], bgr[..., 2] = 10, 20, 30
        assert tuple(to_rgb8(bgr, Path("a.png"))[1, 2]) == (30, 20, 10)

    def test_bgra_drops_alpha(self) -> None:
        bgra = np.array([[[1, 2, 3, 4]]], np.uint8)
        assert to_rgb8(bgra, Path("a.png")).tolist() == [[[3, 2, 1]]]

    def test_grey_repeats(self) -> None:
        assert to_rgb8(np.array([[7]], np.uint8), Path("a.png")).tolist() == [[[7, 7, 7]]]

    def test_uint16_scales_by_257(self) -> None:
        image = np.array([[[0, 257, 65535]]], np.uint16)
        assert to_rgb8(image, Path("a.tif")).tolist() == [[[255, 1, 0]]]

    def test_float_clips_to_unit_range(self) -> None:
        image = np.array([[[-1.0, 0.5, 2.0]]], np.float32)
        assert to_rgb8(image, Path("a.exr")).tolist() == [[[255, 128, 0]]]

    def test_bad_layout_names_file_and_frame(self) -> None:
        with pytest.raises(FootageError, match=r"a\.png frame 4: unsupported pixel layout \(2, 2, 2\)"):
            to_rgb8(np.zeros((2, 2, 2), np.uint8), Path("a.png"), 4)
