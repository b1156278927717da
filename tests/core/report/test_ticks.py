"""core/report/ticks.py: padded limits, 1-2-5 steps, tick values and labels."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.report.ticks import nice_step, padded_limits, tick_label, ticks


class TestPaddedLimits:
    def test_fraction_of_span_each_side(self):
        assert padded_limits(0.0, 10.0, 0.05) == (-0.5, 10.5)

    def test_flat_data_gets_one_unit_each_side(self):
        assert padded_limits(3.0, 3.0) == (2.0, 4.0)

    def test_bad_limits(self):
        with pytest.raises(ValueError, match="finite and increasing"):
            padded_limits(0.0, float("nan"))
        with pytest.raises(ValueError, match="finite and increasing"):
            padded_limits(2.0, 1.0)


class TestNiceStep:
    @pytest.mark.parametrize("span, n, step", [(87.0, 6, 20.0), (1.37, 10, 0.2), (100.0, 10, 10.0), (7.0, 8, 1.0),
                                               (0.031, 5, 0.01)])
    def test_smallest_1_2_5_step(self, span, n, step):
        assert nice_step(span, n) == pytest.approx(step, rel=1e-12)


class TestTicks:
    def test_values_inside_the_limits(self):
        values, step = ticks(4.0, 91.0, max_ticks=6)
        assert step == 20.0 and values.tolist() == [20.0, 40.0, 60.0, 80.0]

    def test_min_step_keeps_whole_frames(self):
        values, step = ticks(0.9, 3.1, max_ticks=10, min_step=1.0)
        assert step == 1.0 and np.allclose(values, [1.0, 2.0, 3.0])


class TestTickLabel:
    def test_decimals_follow_the_step(self):
        assert tick_label(0.30000000000000004, 0.1) == "0.3"
        assert tick_label(40.0, 20.0) == "40"
        assert tick_label(0.05, 0.05) == "0.05"

    def test_negative_zero(self):
        assert tick_label(-1e-17, 0.2) == "0"
