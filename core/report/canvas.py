"""Drawing primitives for plots with OpenCV: anti-aliased solid and dashed polylines, text, vertical text.

Images are (H, W, 3) uint8 BGR; positions are pixels (u right, v down, pixel centres on integers, as cv2).
Colours are given as '#rrggbb'.
"""

from __future__ import annotations

import cv2
import numpy as np

FONT = cv2.FONT_HERSHEY_SIMPLEX
_SHIFT = 4  # sub-pixel bits for cv2's fixed-point drawing


def bgr(hex_colour: str) -> tuple[int, int, int]:
    """'#rrggbb' -> (b, g, r) ints."""
    h = hex_colour.lstrip("#")
    if len(h) != 6:
        raise ValueError(f"colour must be '#rrggbb', got {hex_colour!r}")
    r, g, b = (int(h[i:i + 2], 16) for i in (0, 2, 4))
    return b, g, r


def finite_runs(points: np.ndarray) -> list[np.ndarray]:
    """Split (N, 2) points at rows holding a NaN: the runs of consecutive finite points (single ones too)."""
    ok = np.all(np.isfinite(points), axis=1)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], ok.astype(np.int8), [0]])))
    return [points[a:b] for a, b in zip(edges[::2], edges[1::2])]


def dashes(points: np.ndarray, on: float, off: float) -> list[np.ndarray]:
    """The 'on' pieces of a (N, 2) polyline cut into dashes of ``on`` px separated by ``off`` px gaps."""
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    out = []
    start = 0.0
    while start < s[-1]:
        end = min(start + on, s[-1])
        inner = (s > start) & (s < end)
        at = np.array([np.interp(start, s, points[:, i]) for i in (0, 1)])
        to = np.array([np.interp(end, s, points[:, i]) for i in (0, 1)])
        out.append(np.vstack([at, points[inner], to]))
        start = end + off
    return out


def polyline(img: np.ndarray, points: np.ndarray, colour: str, thickness: int = 2,
             dash: tuple[float, float] | None = None) -> None:
    """Draw (N, 2) pixel points as an anti-aliased line (broken at NaN rows; dashed as (on, off) px).

    A point with no finite neighbour is drawn as a dot of the line's width plus two pixels.
    """
    pieces = []
    for run in finite_runs(np.asarray(points, dtype=np.float64)):
        if len(run) == 1:
            centre = tuple(int(c) for c in np.round(run[0] * (1 << _SHIFT)))
            cv2.circle(img, centre, (thickness + 2) << _SHIFT >> 1, bgr(colour), -1, cv2.LINE_AA, _SHIFT)
            continue
        pieces += dashes(run, *dash) if dash else [run]
    fixed = [np.round(p * (1 << _SHIFT)).astype(np.int32).reshape(-1, 1, 2) for p in pieces]
    if fixed:
        cv2.polylines(img, fixed, False, bgr(colour), thickness, cv2.LINE_AA, _SHIFT)


def text_size(text: str, scale: float, thickness: int = 1) -> tuple[int, int, int]:
    """(width, height above the baseline, depth below it) of ``text`` in pixels."""
    (w, h), base = cv2.getTextSize(text, FONT, scale, thickness)
    return w, h, base


def text(img: np.ndarray, s: str, u: float, v: float, scale: float = 0.5, colour: str = "#000000",
         anchor: str = "left", thickness: int = 1) -> None:
    """Write ``s`` with its baseline at row v; ``anchor`` 'left', 'center' or 'right' at column u."""
    w, _, _ = text_size(s, scale, thickness)
    x = {"left": u, "center": u - w / 2.0, "right": u - w}[anchor]
    cv2.putText(img, s, (int(round(x)), int(round(v))), FONT, scale, bgr(colour), thickness, cv2.LINE_AA)


def vertical_text(img: np.ndarray, s: str, u: float, v: float, scale: float = 0.5, colour: str = "#000000") -> None:
    """Write ``s`` reading bottom to top, centred on row v, its top (the glyphs' upper side) at column u."""
    w, h, base = text_size(s, scale)
    tile = np.full((h + base + 2, w + 2, 3), 255, np.uint8)
    text(tile, s, 1, h + 1, scale, colour)
    tile = cv2.rotate(tile, cv2.ROTATE_90_COUNTERCLOCKWISE)
    top, left = int(round(v - tile.shape[0] / 2.0)), int(round(u))
    t0, l0 = max(0, top), max(0, left)
    t1, l1 = min(img.shape[0], top + tile.shape[0]), min(img.shape[1], left + tile.shape[1])
    if t1 > t0 and l1 > l0:
        region = img[t0:t1, l0:l1]
        np.minimum(region, tile[t0 - top:t1 - top, l0 - left:l1 - left], out=region)
