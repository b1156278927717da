"""The angle plot (paper Fig. 20): knee and hip flexion, left and right, over time; the truth dashed.

Drawn with OpenCV (already bundled) into a PNG: one panel per angle, frames or seconds on the x axis,
degrees on the y axis, a legend above the panels and the take's name in the title.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import cv2
import numpy as np

from ..take.atomic import write_bytes_atomic
from . import canvas
from .ticks import padded_limits, tick_label, ticks

PANELS: tuple[tuple[str, str], ...] = (("knee_flexion", "Knee flexion"), ("hip_flexion", "Hip flexion"))
SIDE_COLOURS: dict[str, str] = {"L": "#1f77b4", "R": "#d62728"}  # left blue, right red (truth in the same hue)
SIDE_NAMES: dict[str, str] = {"L": "left", "R": "right"}
DASH_PX: tuple[float, float] = (10.0, 6.0)  # truth: 10 px on, 6 px off
LINE_PX = 2
GRID, SPINE, WHITE = "#e0e0e0", "#000000", "#ffffff"
_TOP, _BOTTOM, _LEFT, _RIGHT, _GAP = 84, 58, 84, 24, 34  # margins around / between the panels, px


class PlotError(ValueError):
    """Bad input to the plot (names the column or the file)."""


@dataclass(frozen=True)
class AxesBox:
    """One panel's plotting area in the PNG and its data limits.

    Pixel coordinates: column u to the right, row v down, pixel centres on integers (the OpenCV
    convention); the spines lie on the rows ``top``/``bottom`` and columns ``left``/``right``, where the
    data limits ``xlim`` (x-axis unit) and ``ylim`` (degrees) fall.
    """

    left: float
    top: float
    right: float
    bottom: float
    xlim: tuple[float, float]
    ylim: tuple[float, float]

    def to_pixel(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(u, v) pixel positions of data points (x in the x-axis unit, y in degrees)."""
        fx = (np.asarray(x, dtype=np.float64) - self.xlim[0]) / (self.xlim[1] - self.xlim[0])
        fy = (np.asarray(y, dtype=np.float64) - self.ylim[0]) / (self.ylim[1] - self.ylim[0])
        return self.left + fx * (self.right - self.left), self.bottom - fy * (self.bottom - self.top)


def _broken_at_gaps(frames: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Insert a NaN between frames that are not consecutive, so no line is drawn across untracked frames."""
    gaps = np.flatnonzero(np.diff(frames) > 1) + 1
    return (np.insert(frames.astype(np.float64), gaps, np.nan), np.insert(values.astype(np.float64), gaps, np.nan))


def _column(values: Mapping[str, np.ndarray], name: str, n: int, source: str) -> np.ndarray:
    if name not in values:
        raise PlotError(f"{source}: no column '{name}'")
    v = np.asarray(values[name], dtype=np.float64).reshape(-1)
    if v.size != n:
        raise PlotError(f"{source}: column '{name}' has {v.size} values for {n} frames")
    return v


def _curves(frames: np.ndarray, angles: Mapping[str, np.ndarray],
            truth: tuple[np.ndarray, Mapping[str, np.ndarray]] | None) -> dict[tuple[str, str, str], tuple]:
    """(panel, side, 'tracked' | 'truth') -> (frames, degrees) with NaN at gaps; truth cut to the tracked span."""
    out = {}
    for base, _ in PANELS:
        for side in SIDE_COLOURS:
            name = f"{base}_{side}"
            out[(base, side, "tracked")] = _broken_at_gaps(frames, _column(angles, name, frames.size, "tracked angles"))
            if truth is not None:
                t_frames = np.asarray(truth[0]).reshape(-1)
                keep = (t_frames >= frames[0]) & (t_frames <= frames[-1])
                tv = _column(truth[1], name, t_frames.size, "truth angles")[keep]
                out[(base, side, "truth")] = _broken_at_gaps(t_frames[keep], tv)
    return out


def _legend(img: np.ndarray, entries: list[tuple[str, str, bool]], v: float) -> None:
    """One centred row of (colour, label, dashed) entries with its baseline at row v."""
    sample, pad, space = 34, 8, 28
    widths = [sample + pad + canvas.text_size(label, 0.5)[0] for _, label, _ in entries]
    u = (img.shape[1] - (sum(widths) + space * (len(entries) - 1))) / 2.0
    for (colour, label, dashed), w in zip(entries, widths):
        y = v - 5
        canvas.polyline(img, np.array([[u, y], [u + sample, y]]), colour, LINE_PX, (8.0, 5.0) if dashed else None)
        canvas.text(img, label, u + sample + pad, v)
        u += w + space


def _panel(img: np.ndarray, box: AxesBox, label: str, x_ticks: tuple, last: bool) -> None:
    """Grid, spines, tick marks and labels of one panel (the curves are drawn by the caller)."""
    l, t, r, b = (int(round(c)) for c in (box.left, box.top, box.right, box.bottom))
    y_values, y_step = ticks(*box.ylim, max_ticks=6)
    for y in y_values:
        v = box.to_pixel(box.xlim[0], y)[1]
        cv2.line(img, (l, int(round(v))), (r, int(round(v))), canvas.bgr(GRID), 1)
        cv2.line(img, (l - 5, int(round(v))), (l, int(round(v))), canvas.bgr(SPINE), 1)
        canvas.text(img, tick_label(y, y_step), l - 9, v + 5, anchor="right")
    x_values, x_step = x_ticks
    for x in x_values:
        u = int(round(box.to_pixel(x, box.ylim[0])[0]))
        cv2.line(img, (u, t), (u, b), canvas.bgr(GRID), 1)
        cv2.line(img, (u, b), (u, b + 5), canvas.bgr(SPINE), 1)
        if last:
            canvas.text(img, tick_label(x, x_step), u, b + 22, anchor="center")
    canvas.vertical_text(img, f"{label} (deg)", 10, (t + b) / 2.0)


def _spines(img: np.ndarray, box: AxesBox) -> None:
    l, t, r, b = (int(round(c)) for c in (box.left, box.top, box.right, box.bottom))
    cv2.rectangle(img, (l, t), (r, b), canvas.bgr(SPINE), 1)


def plot_angles(path: Path | str, frames: np.ndarray, angles: Mapping[str, np.ndarray], take_name: str, *,
                truth: tuple[np.ndarray, Mapping[str, np.ndarray]] | None = None, fps: float | None = None,
                size: tuple[int, int] = (1200, 800)) -> dict[str, AxesBox]:
    """Draw knee and hip flexion (L, R) of the tracked frames, the truth dashed, and write a PNG atomically.

    Args:
        path: PNG file to write (its folder must exist).
        frames: (F,) tracked frame numbers, increasing; the lines break at untracked frames.
        angles: column -> (F,) degrees; needs knee_flexion_L/R and hip_flexion_L/R.
        take_name: shown in the title.
        truth: (T,) frames and column -> (T,) degrees (as from read_angles_csv), drawn over the tracked span.
        fps: frames per second: the x axis in seconds from the first tracked frame (None: frame numbers).
        size: (width, height) of the PNG in pixels (at least 400 x 300).

    Returns:
        panel ("knee_flexion", "hip_flexion") -> its AxesBox in the PNG.
    """
    path = Path(path)
    frames = np.asarray(frames).reshape(-1)
    if frames.size == 0:
        raise PlotError(f"{path}: no tracked frames to plot")
    if np.any(np.diff(frames) <= 0):
        raise PlotError(f"{path}: frame numbers must increase")
    if not path.parent.is_dir():
        raise PlotError(f"{path}: folder {path.parent} does not exist")
    if fps is not None and not fps > 0:
        raise PlotError(f"{path}: fps must be positive, got {fps}")
    width, height = int(size[0]), int(size[1])
    if width < 400 or height < 300:
        raise PlotError(f"{path}: plot size {width}x{height} px is too small (at least 400x300)")
    curves = _curves(frames, angles, truth)

    def x_of(f: np.ndarray) -> np.ndarray:
        return f if fps is None else (f - frames[0]) / fps

    xlim = padded_limits(float(x_of(frames[0])), float(x_of(frames[-1])), 0.02)
    x_ticks = ticks(*xlim, max_ticks=10, min_step=1.0 if fps is None else 0.0)
    img = np.full((height, width, 3), 255, np.uint8)
    title = f"{take_name}: knee and hip flexion" + (", tracked (solid) and truth (dashed)" if truth else ", tracked")
    canvas.text(img, title, width / 2.0, 30, scale=0.65, anchor="center")
    kinds = ("tracked", "truth") if truth is not None else ("tracked",)
    _legend(img, [(SIDE_COLOURS[s], f"{SIDE_NAMES[s]}, {k}", k == "truth") for s in SIDE_COLOURS for k in kinds], 60)
    panel_h = (height - _TOP - _BOTTOM - _GAP * (len(PANELS) - 1)) / len(PANELS)
    out: dict[str, AxesBox] = {}
    for i, (base, label) in enumerate(PANELS):
        values = np.concatenate([v for (b, _, _), (_, v) in curves.items() if b == base])
        values = values[np.isfinite(values)]
        if values.size == 0:
            raise PlotError(f"{path}: no finite {base} values to plot")
        top = round(_TOP + i * (panel_h + _GAP))
        box = AxesBox(left=_LEFT, top=top, right=width - _RIGHT, bottom=round(top + panel_h), xlim=xlim,
                      ylim=padded_limits(float(values.min()), float(values.max()), 0.08))
        _panel(img, box, label, x_ticks, last=i == len(PANELS) - 1)
        for (b, side, kind), (f, v) in curves.items():
            if b == base:
                u, w = box.to_pixel(x_of(f), v)
                canvas.polyline(img, np.stack([u, w], axis=1), SIDE_COLOURS[side], LINE_PX,
                                DASH_PX if kind == "truth" else None)
        _spines(img, box)
        out[base] = box
    canvas.text(img, "frame" if fps is None else f"time (s) from frame {int(frames[0])}",
                (_LEFT + width - _RIGHT) / 2.0, height - 10, anchor="center")
    ok, png = cv2.imencode(".png", img)
    if not ok:
        raise PlotError(f"{path}: OpenCV could not encode the PNG")
    write_bytes_atomic(path, png.tobytes())
    return out
