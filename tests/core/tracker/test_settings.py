"""core/tracker/settings: the first frame's ICP budget and the checks of its counts."""

from __future__ import annotations

import pytest

from drapecap.core.tracker.settings import TrackerSettings


class TestFirstIcpIterations:
    def test_factor_times_the_rounds(self):
        assert TrackerSettings().first_icp_iterations == 3 * TrackerSettings().icp_iterations
        assert TrackerSettings(icp_iterations=4, first_icp_factor=2).first_icp_iterations == 8

    @pytest.mark.parametrize("field", ["first_icp_factor", "search_refined"])
    def test_counts_below_one_named(self, field: str):
        with pytest.raises(ValueError, match=f"{field} must be >= 1, got 0"):
            TrackerSettings(**{field: 0})
