"""core/segmentation/foreground.py: the difference of a view from its clean plate."""

from __future__ import annotations

import numpy as np

from drapecap.core.segmentation.foreground import plate_difference


class TestPlateDifference:
    def test_largest_absolute_channel_difference(self):
        img = np.array([[[0, 10, 255], [7, 7, 7]]], np.uint8)
        plate = np.array([[[5, 5, 0], [7, 9, 7]]], np.uint8)
        d = plate_difference(img, plate)
        assert d.dtype == np.uint8 and d.tolist() == [[255, 2]]
