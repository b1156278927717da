"""core/filtering/zero_phase.py: amplitude, phase and stop-band of the zero-phase Butterworth low-pass."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.filtering import DEFAULT_ORDER, FilterError, lowpass_sos, min_run_length, zero_phase_lowpass

FPS = 60.0
CUTOFF = 6.0
FRAMES = np.arange(1, 241)  # 4 s


def sine(freq_hz: float, frames: np.ndarray = FRAMES) -> np.ndarray:
    return np.sin(2 * np.pi * freq_hz * (frames - frames[0]) / FPS + 0.3)


def middle(x: np.ndarray) -> np.ndarray:
    """The central half of a run, away from the end transients."""
    n = len(x)
    return x[n // 4: 3 * n // 4]


class TestLowpassSos:
    def test_minus_3db_at_cutoff(self):
        from scipy import signal

        _, h = signal.sosfreqz(lowpass_sos(CUTOFF, FPS), worN=[CUTOFF], fs=FPS)
        assert abs(h[0]) == pytest.approx(2 ** -0.5, abs=1e-9)
        assert len(lowpass_sos(CUTOFF, FPS)) == DEFAULT_ORDER // 2

    @pytest.mark.parametrize("cutoff, fps", [(0.0, 60.0), (30.0, 60.0), (-1.0, 60.0), (5.0, 0.0)])
    def test_rejects_bad_settings(self, cutoff, fps):
        with pytest.raises(FilterError, match="cut-off|sample rate"):
            lowpass_sos(cutoff, fps)


class TestZeroPhaseLowpass:
    def test_half_cutoff_keeps_amplitude_and_phase(self):
        x = sine(CUTOFF / 2)
        y = zero_phase_lowpass(x, FRAMES, FPS, CUTOFF)
        ratio = np.abs(middle(y)).max() / np.abs(middle(x)).max()
        assert abs(ratio - 1) < 0.02
        # the expected gain is |H(fc/2)|^2 = 1 / (1 + 0.5^8) for order 4
        assert ratio == pytest.approx(1 / (1 + 0.5 ** (2 * DEFAULT_ORDER)), abs=2e-3)
        # no phase lag: every peak on the same sample, cross-correlation maximal at lag 0
        peaks_x = np.flatnonzero((x[1:-1] > x[:-2]) & (x[1:-1] > x[2:])) + 1
        peaks_y = np.flatnonzero((y[1:-1] > y[:-2]) & (y[1:-1] > y[2:])) + 1
        assert peaks_y.tolist() == peaks_x.tolist()
        xm, ym = middle(x), middle(y)
        lags = np.arange(-10, 11)
        xc = [np.dot(np.roll(ym, k), xm) for k in lags]
        assert lags[int(np.argmax(xc))] == 0

    def test_four_times_cutoff_attenuated_by_the_order(self):
        x = sine(4 * CUTOFF)
        y = zero_phase_lowpass(x, FRAMES, FPS, CUTOFF)
        gain = np.abs(middle(y)).max() / np.abs(middle(x)).max()
        assert gain <= 1 / (1 + 4.0 ** (2 * DEFAULT_ORDER))  # forward + backward: the squared analog response

    def test_lower_order_attenuates_less(self):
        x = sine(4 * CUTOFF)
        gain2 = np.abs(middle(zero_phase_lowpass(x, FRAMES, FPS, CUTOFF, order=2))).max()
        assert 1 / (1 + 4.0 ** 8) < gain2 <= 1 / (1 + 4.0 ** 4)

    def test_runs_filtered_separately_and_short_runs_kept(self):
        long_run = np.arange(10, 10 + 80)
        short_run = np.arange(100, 100 + min_run_length() - 1)
        frames = np.concatenate([long_run, short_run])
        rng = np.random.default_rng(0)
        x = np.column_stack([rng.normal(size=frames.size), np.cos(frames / 7.0)])
        y = zero_phase_lowpass(x, frames, FPS, CUTOFF)
        assert y.shape == x.shape
        assert np.array_equal(y[80:], x[80:])
        alone = zero_phase_lowpass(x[:80], long_run, FPS, CUTOFF)
        assert np.array_equal(y[:80], alone)
        assert np.std(np.diff(y[:80, 0])) < 0.5 * np.std(np.diff(x[:80, 0]))

    def test_run_of_exactly_min_length_is_filtered(self):
        n = min_run_length()
        frames = np.arange(n)
        x = np.random.default_rng(1).normal(size=n)
        assert not np.allclose(zero_phase_lowpass(x, frames, FPS, CUTOFF), x)

    def test_constant_unchanged_and_ramp_unchanged_away_from_the_ends(self):
        x = np.column_stack([np.full(FRAMES.size, 2.5), 0.01 * FRAMES])
        y = zero_phase_lowpass(x, FRAMES, FPS, CUTOFF)
        assert np.allclose(y[:, 0], 2.5, atol=1e-12)
        assert np.allclose(middle(y[:, 1]), middle(x[:, 1]), atol=1e-9)

    def test_shape_mismatch(self):
        with pytest.raises(FilterError, match="3 frames but values of shape"):
            zero_phase_lowpass(np.zeros(4), np.arange(3), FPS, CUTOFF)
