"""Axis limits and tick positions at 1, 2, 5 x 10^k steps."""

from __future__ import annotations

import math

import numpy as np


def padded_limits(lo: float, hi: float, fraction: float = 0.05) -> tuple[float, float]:
    """(lo, hi) widened by ``fraction`` of the span on each side (by 1 on each side when lo == hi)."""
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi < lo:
        raise ValueError(f"axis limits must be finite and increasing, got {lo}, {hi}")
    pad = (hi - lo) * fraction if hi > lo else 1.0
    return lo - pad, hi + pad


def nice_step(span: float, max_ticks: int) -> float:
    """The smallest step 1, 2 or 5 x 10^k with at most ``max_ticks`` steps over ``span`` (> 0)."""
    raw = span / max(1, max_ticks)
    k = math.floor(math.log10(raw))
    for m in (1.0, 2.0, 5.0, 10.0):
        if m * 10.0 ** k >= raw * (1 - 1e-12):
            return m * 10.0 ** k
    return 10.0 ** (k + 1)


def ticks(lo: float, hi: float, max_ticks: int = 8, min_step: float = 0.0) -> tuple[np.ndarray, float]:
    """Tick values in [lo, hi] at a nice step of at least ``min_step`` (at most ``max_ticks`` + 1), and the step."""
    step = max(nice_step(hi - lo, max_ticks), min_step)
    first = math.ceil(lo / step - 1e-9)
    last = math.floor(hi / step + 1e-9)
    return np.arange(first, last + 1) * step, step


def tick_label(value: float, step: float) -> str:
    """``value`` with as many decimals as the step needs (``-0`` printed as ``0``)."""
    decimals = max(0, -math.floor(math.log10(step) + 1e-9))
    text = f"{value:.{decimals}f}"
    return "0" if float(text) == 0 else text
