"""core/tracker/settings: the first frame's ICP budget, the checks of its counts, one object per stage."""

from __future__ import annotations

from dataclasses import FrozenInstanceError, fields

import pytest

from drapecap.core.cloth import DrapeParams
from drapecap.core.tracker.settings import IcpSettings, StartSearchSettings, TrackerSettings, with_icp_iterations


class TestFirstIcpIterations:
    def test_factor_times_the_rounds(self):
        assert TrackerSettings().first_icp_iterations == 3 * TrackerSettings().icp.iterations
        settings = TrackerSettings(icp=IcpSettings(iterations=4), start=StartSearchSettings(icp_factor=2))
        assert settings.first_icp_iterations == 8

    @pytest.mark.parametrize("field", ["icp_factor", "refined"])
    def test_counts_below_one_named(self, field: str):
        with pytest.raises(ValueError, match=f"{field} must be >= 1, got 0"):
            StartSearchSettings(**{field: 0})


class TestGroups:
    def test_every_stage_has_its_group_and_the_draping_is_one_of_them(self):
        names = [f.name for f in fields(TrackerSettings)]
        assert names == ["outer_iterations", "velocity_prediction", "seed", "start", "segmentation", "icp", "skirt",
                         "wind", "tilt", "priors", "cloth"]
        assert isinstance(TrackerSettings().cloth, DrapeParams)

    def test_groups_are_frozen(self):
        with pytest.raises(FrozenInstanceError):
            TrackerSettings().icp.iterations = 3

    def test_with_icp_iterations_changes_only_the_rounds(self):
        base = TrackerSettings()
        out = with_icp_iterations(base, 4)
        assert out.icp.iterations == 4 and out.icp.tolerance == base.icp.tolerance
        assert out.cloth is base.cloth and out.start is base.start
