"""core/report/canvas.py: colours, NaN runs, dash lengths, drawn pixels of lines and vertical text."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.report.canvas import bgr, dashes, finite_runs, polyline, text_size, vertical_text


class TestBgr:
    def test_hex_to_bgr(self):
        assert bgr("#1f77b4") == (0xB4, 0x77, 0x1F)

    def test_bad_colour(self):
        with pytest.raises(ValueError, match="'#rrggbb'"):
            bgr("#fff")


class TestFiniteRuns:
    def test_split_at_nan(self):
        p = np.array([[0, 0], [1, 1], [np.nan, np.nan], [3, 3], [np.nan, 0], [5, 5], [6, 6], [7, 7.0]])
        runs = finite_runs(p)
        assert [r[:, 0].tolist() for r in runs] == [[0.0, 1.0], [3.0], [5.0, 6.0, 7.0]]


class TestDashes:
    def test_straight_line_dash_lengths(self):
        line = np.array([[0.0, 0.0], [60.0, 80.0]])  # 100 px long
        pieces = dashes(line, on=10.0, off=6.0)
        lengths = [np.linalg.norm(np.diff(p, axis=0), axis=1).sum() for p in pieces]
        starts = [np.linalg.norm(p[0]) for p in pieces]
        assert np.allclose(starts, np.arange(0, 100, 16))
        assert np.allclose(lengths, [10.0] * 6 + [4.0])

    def test_dash_follows_corners(self):
        pieces = dashes(np.array([[0.0, 0.0], [5.0, 0.0], [5.0, 5.0]]), on=8.0, off=100.0)
        assert len(pieces) == 1 and np.allclose(pieces[0], [[0, 0], [5, 0], [5, 3]])


class TestPolyline:
    def test_pixels_on_the_line_only(self):
        img = np.full((40, 80, 3), 255, np.uint8)
        polyline(img, np.array([[5.0, 20.0], [70.0, 20.0]]), "#d62728", thickness=2)
        assert np.array_equal(img[20, 10:65], np.tile([0x28, 0x27, 0xD6], (55, 1)))
        assert np.all(img[:17] == 255) and np.all(img[24:] == 255)

    def test_nan_breaks_the_line(self):
        img = np.full((40, 80, 3), 255, np.uint8)
        polyline(img, np.array([[5.0, 20.0], [30.0, 20.0], [np.nan, np.nan], [50.0, 20.0], [75.0, 20.0]]), "#000000")
        assert img[20, 20].max() == 0 and img[20, 40].min() == 255

    def test_isolated_point_is_a_dot(self):
        img = np.full((40, 80, 3), 255, np.uint8)
        polyline(img, np.array([[np.nan, np.nan], [40.0, 20.0], [np.nan, np.nan]]), "#000000", thickness=2)
        rows, cols = np.nonzero(img.min(axis=2) < 128)
        assert img[20, 40].max() == 0 and rows.ptp() <= 4 and cols.ptp() <= 4
        assert abs(rows.mean() - 20) < 0.5 and abs(cols.mean() - 40) < 0.5


class TestVerticalText:
    def test_text_is_turned_upright(self):
        img = np.full((200, 60, 3), 255, np.uint8)
        vertical_text(img, "Knee flexion (deg)", 10, 100)
        rows, cols = np.nonzero(img.min(axis=2) < 128)
        w, h, _ = text_size("Knee flexion (deg)", 0.5)
        assert cols.min() >= 10 and cols.max() - cols.min() <= h + 4  # as wide as the font is high
        assert rows.max() - rows.min() > 0.8 * w  # as tall as the text is long
        assert abs((rows.max() + rows.min()) / 2 - 100) < 3  # centred on row 100
