"""core/calibration/image_size.py: image size estimated from the principal point."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.calibration.image_size import size_from_principal_point


def _K(cx: float, cy: float) -> np.ndarray:
    return np.array([[1000.0, 0, cx], [0, 1000.0, cy], [0, 0, 1]])


class TestSizeFromPrincipalPoint:
    @pytest.mark.parametrize("cx, cy, size", [
        (959.5, 539.5, (1920, 1080)),   # pixel centres on integers: c = (w - 1) / 2
        (960.0, 540.0, (1920, 1080)),   # c = w / 2
        (960.6, 542.9, (1920, 1088)),   # EasyMocap example: nearest standard sizes within 1 %
        (319.5, 239.5, (640, 480)),
        (700.0, 700.0, (1400, 1400)),   # no standard size within 1 %: the raw even estimate
    ])
    def test_cases(self, cx: float, cy: float, size: tuple[int, int]) -> None:
        assert size_from_principal_point(_K(cx, cy)) == size
