"""core/report/plot.py: the PNG's size, its axes where the layout says, and every curve's pixels where the data says."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from drapecap.core.report.plot import PANELS, SIDE_COLOURS, PlotError, plot_angles

FRAMES = np.arange(1, 81)
PHASE = 2 * np.pi * FRAMES / 40.0
# Tracked: sines of known amplitude; truth: the same shifted by +15 deg (so tracked and truth never overlap).
TRACKED = {"knee_flexion_L": 40 + 30 * np.sin(PHASE), "knee_flexion_R": 40 + 30 * np.cos(PHASE),
           "hip_flexion_L": 10 + 20 * np.sin(PHASE), "hip_flexion_R": 10 - 20 * np.sin(PHASE)}
TRUTH = {k: v + 15.0 for k, v in TRACKED.items()}
SIZE = (1000, 700)


def rgb(hex_colour: str) -> np.ndarray:
    return np.array([int(hex_colour[i:i + 2], 16) for i in (1, 3, 5)], dtype=np.float64)


def read_rgb(path) -> np.ndarray:
    return cv2.imread(str(path), cv2.IMREAD_COLOR)[:, :, ::-1].astype(np.float64)


def colour_rows(img: np.ndarray, u: int, colour: str, tol: float = 40.0) -> np.ndarray:
    """Rows of column u whose pixel is within ``tol`` (RGB distance) of ``colour``."""
    return np.flatnonzero(np.linalg.norm(img[:, u] - rgb(colour), axis=1) < tol)


def expected_rows(box, frames, values, u: np.ndarray) -> np.ndarray:
    """Row of the polyline (frames, values) at pixel columns u (NaN outside its frames)."""
    x = box.xlim[0] + (u - box.left) / (box.right - box.left) * (box.xlim[1] - box.xlim[0])
    y = np.interp(x, frames, values, left=np.nan, right=np.nan)
    return box.to_pixel(x, y)[1]


@pytest.fixture(scope="module")
def drawn(tmp_path_factory):
    path = tmp_path_factory.mktemp("plot") / "angles.png"
    layout = plot_angles(path, FRAMES, TRACKED, "sine take", truth=(FRAMES, TRUTH), size=SIZE)
    return path, layout, read_rgb(path)


class TestPlotAngles:
    def test_png_size_and_axes_frames(self, drawn):
        path, layout, img = drawn
        assert path.is_file() and not list(path.parent.glob(".partial-*"))
        assert img.shape == (SIZE[1], SIZE[0], 3)
        assert set(layout) == {base for base, _ in PANELS}
        for box in layout.values():
            assert box.xlim[0] < FRAMES[0] and box.xlim[1] > FRAMES[-1]  # frames on the x axis (fps not given)
            cols = slice(int(box.left) + 5, int(box.right) - 5)
            rows = slice(int(box.top) + 5, int(box.bottom) - 5)
            # the black spines lie on the reported edges (within a pixel), not inside the area
            for r in (box.top, box.bottom):
                band = img[int(round(r)) - 1:int(round(r)) + 2, cols].mean(axis=(1, 2))
                assert band.min() < 60, r
            for c in (box.left, box.right):
                band = img[rows, int(round(c)) - 1:int(round(c)) + 2].mean(axis=(0, 2))
                assert band.min() < 60, c
            assert img[rows, cols].mean() > 200  # mostly white inside

    @pytest.mark.parametrize("base", [b for b, _ in PANELS])
    def test_curves_where_the_data_says(self, drawn, base):
        _, layout, img = drawn
        box = layout[base]
        first, last = box.to_pixel(FRAMES[[0, -1]], [0.0, 0.0])[0]
        u = np.arange(int(np.ceil(first)), int(last) + 1)
        curves = {(side, kind): expected_rows(box, FRAMES, values[f"{base}_{side}"], u)
                  for side in SIDE_COLOURS for kind, values in (("tracked", TRACKED), ("truth", TRUTH))}
        assert np.all(np.isfinite(np.concatenate(list(curves.values()))))
        for (side, kind), rows in curves.items():
            others = np.array([r for key, r in curves.items() if key != (side, kind)])
            clear = np.all(np.abs(others - rows) > 8, axis=0)  # columns where no other curve is near
            hits = np.array([np.any(np.abs(colour_rows(img, c, SIDE_COLOURS[side]) - r) <= 2)
                             for c, r in zip(u[clear], rows[clear])])
            print(f"{base} {side} {kind}: curve colour within 2 px of the data in {hits.mean():.0%} "
                  f"of {clear.sum()} clear columns")
            assert clear.sum() > 200
            if kind == "tracked":
                assert hits.all()  # solid
            else:  # dashed: mostly present, with a gap every dash (16 px period along the line)
                gaps = np.count_nonzero(np.diff(hits.astype(int)) == -1)
                print(f"  {gaps} gaps")
                assert hits.mean() > 0.5 and gaps > clear.sum() / 32
        for side, colour in SIDE_COLOURS.items():  # the colour appears nowhere else inside the area
            near = np.array([curves[(side, "tracked")], curves[(side, "truth")]])
            for c, i in zip(u[::25], range(0, len(u), 25)):
                found = colour_rows(img, c, colour)
                found = found[(found > box.top + 2) & (found < box.bottom - 2)]
                assert np.all(np.min(np.abs(found[None] - near[:, i:i + 1]), axis=0) <= 4), (side, c)

    def test_seconds_axis_and_gaps(self, tmp_path):
        keep = (FRAMES < 30) | (FRAMES > 34)  # frames 30..34 not tracked
        path = tmp_path / "gaps.png"
        layout = plot_angles(path, FRAMES[keep], {k: v[keep] for k, v in TRACKED.items()}, "gaps", fps=50.0,
                             size=(800, 600))
        img = read_rgb(path)
        assert img.shape == (600, 800, 3)
        box = layout["knee_flexion"]
        assert box.xlim[0] < 0.0 < (FRAMES[-1] - 1) / 50.0 < box.xlim[1]  # seconds from the first frame
        u_gap = box.to_pixel(np.array([(31.5 - 1) / 50.0]), np.array([0.0]))[0][0]
        u_in = box.to_pixel(np.array([(20 - 1) / 50.0]), np.array([0.0]))[0][0]
        inside = lambda u: colour_rows(img, int(round(u)), SIDE_COLOURS["L"])  # noqa: E731
        in_area = lambda r: r[(r > box.top + 2) & (r < box.bottom - 2)]  # noqa: E731
        assert in_area(inside(u_in)).size > 0
        assert in_area(inside(u_gap)).size == 0  # no line drawn across the untracked frames

    def test_single_frame_is_a_dot(self, tmp_path):
        path = tmp_path / "one.png"
        one = {k: v[:1] for k, v in TRACKED.items()}
        layout = plot_angles(path, FRAMES[:1], one, "one", size=(600, 400))
        img = read_rgb(path)
        box = layout["knee_flexion"]
        u, v = box.to_pixel(FRAMES[:1], one["knee_flexion_L"])
        assert box.xlim == (FRAMES[0] - 1.0, FRAMES[0] + 1.0)
        assert np.abs(colour_rows(img, int(round(u[0])), SIDE_COLOURS["L"]) - v[0]).min() <= 1

    def test_bad_input(self, tmp_path):
        with pytest.raises(PlotError, match="no column 'hip_flexion_R'"):
            plot_angles(tmp_path / "a.png", FRAMES, {k: v for k, v in TRACKED.items() if k != "hip_flexion_R"}, "x")
        with pytest.raises(PlotError, match=r"truth angles: column 'knee_flexion_L' has 3 values for 80 frames"):
            plot_angles(tmp_path / "a.png", FRAMES, TRACKED, "x",
                        truth=(FRAMES, {**TRUTH, "knee_flexion_L": [1, 2, 3]}))
        with pytest.raises(PlotError, match="does not exist"):
            plot_angles(tmp_path / "no" / "a.png", FRAMES, TRACKED, "x")
        with pytest.raises(PlotError, match="must increase"):
            plot_angles(tmp_path / "a.png", FRAMES[::-1], TRACKED, "x")
        assert list(tmp_path.iterdir()) == []
