"""Zero-phase Butterworth low-pass of curves sampled on tracked frames (scipy.signal ``sosfiltfilt``).

Filter: a Butterworth low-pass of order ``order`` (default 4) whose -3 dB frequency is the cut-off,
run forward and backward (``sosfiltfilt``), so the result has no phase shift and its magnitude
response is the square of the single pass's: ``1 / (1 + (f / fc)^(2 order))`` for the analog
prototype (-6 dB at the cut-off; the bilinear transform only attenuates more near Nyquist).
Order 4 keeps a sine at half the cut-off within 0.4 % and attenuates one at 4x the cut-off by at
least ``1 + 4^8`` (-96 dB).

Gaps: each run of consecutive frames is filtered on its own (no values are invented for untracked
frames). ``sosfiltfilt`` pads each end with an odd reflection of ``min_run_length(order) - 1``
samples; runs shorter than :func:`min_run_length` are returned unchanged (too short to be filtered
without the padding dominating them).
"""

from __future__ import annotations

import numpy as np
from scipy import signal

from .runs import consecutive_runs

DEFAULT_ORDER = 4


class FilterError(ValueError):
    """Bad filter settings (cut-off, sample rate, order, shapes)."""


def lowpass_sos(cutoff_hz: float, fps: float, order: int = DEFAULT_ORDER) -> np.ndarray:
    """(S, 6) second-order sections of the digital Butterworth low-pass (cut-off in Hz at ``fps`` samples/s)."""
    if not fps > 0:
        raise FilterError(f"sample rate must be positive, got {fps} fps")
    if not 0 < cutoff_hz < fps / 2:
        raise FilterError(f"cut-off {cutoff_hz} Hz must be between 0 and the Nyquist frequency {fps / 2:g} Hz "
                          f"(scene rate {fps:g} fps)")
    if int(order) != order or order < 1:
        raise FilterError(f"filter order must be a positive integer, got {order}")
    return signal.butter(int(order), cutoff_hz, btype="low", fs=fps, output="sos")


def _padlen(order: int) -> int:
    """sosfiltfilt's default padding for an order-``order`` Butterworth (no zero coefficients)."""
    return 3 * (2 * ((int(order) + 1) // 2) + 1)


def min_run_length(order: int = DEFAULT_ORDER) -> int:
    """Shortest run of consecutive frames that is filtered (shorter runs are left as they are)."""
    return _padlen(order) + 1


def zero_phase_lowpass(values: np.ndarray, frames: np.ndarray, fps: float, cutoff_hz: float,
                       order: int = DEFAULT_ORDER) -> np.ndarray:
    """Low-pass ``values`` (F,) or (F, C) sampled at integer ``frames`` (F,), each consecutive run separately.

    Args:
        values: samples, any unit; columns are filtered independently.
        frames: (F,) strictly increasing whole frame numbers.
        fps: samples per second (the scene's frame rate).
        cutoff_hz: the single pass's -3 dB frequency, Hz.
    Returns:
        Array of the same shape; runs shorter than ``min_run_length(order)`` unchanged.
    """
    x = np.asarray(values, dtype=np.float64)
    f = np.asarray(frames).reshape(-1)
    if x.shape[:1] != f.shape:
        raise FilterError(f"{f.size} frames but values of shape {x.shape}")
    sos = lowpass_sos(cutoff_hz, fps, order)
    out = x.copy()
    pad = _padlen(order)
    for run in consecutive_runs(f):
        if run.stop - run.start > pad:
            out[run] = signal.sosfiltfilt(sos, x[run], axis=0, padtype="odd", padlen=pad)
    return out
