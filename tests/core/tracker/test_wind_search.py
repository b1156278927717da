"""core/tracker/wind_search.py: the wind search with a skirt (paper §3-4) and its heading convention."""

from __future__ import annotations

import numpy as np

from drapecap.core.tracker.settings import SegmentationSettings, TrackerSettings, WindSearchSettings
from drapecap.core.tracker.timing import StageTimer
from drapecap.core.tracker.wind_search import wind_from, wind_heading

from .capsule_scene import backgrounds, capsule_model, render_skirted, ring_cameras, skirted, walk_poses


class TestWindFrom:
    def test_heading_convention(self):
        np.testing.assert_allclose(wind_from(0.0, 10.0).direction, [0, 1, 0], atol=1e-12)  # towards the back
        np.testing.assert_allclose(wind_from(90.0, 10.0).direction, [-1, 0, 0], atol=1e-12)  # towards the right
        assert wind_from(45.0, 0.0) is None

    def test_round_trip(self):
        for h in (0.0, 30.0, 135.0, 271.5):
            assert abs(wind_heading(wind_from(h, 5.0)) - h) < 1e-9


class TestEstimateWind:
    def test_force_stays_within_its_limit(self):
        from drapecap.core.correspondence import target_from_mask
        from drapecap.core.segmentation import foreground_mask
        from drapecap.core.tracker.fit import silhouette_ious
        from drapecap.core.tracker.wind_search import estimate_wind

        model = skirted(capsule_model())
        cams = ring_cameras()
        plates = backgrounds(cams)
        x = walk_poses(model, 1)[0]
        images = render_skirted(model, cams, plates, x, wind_from(0.0, 40.0))  # a strong wind in the footage
        targets = [target_from_mask(foreground_mask(im, pl)) for im, pl in zip(images, plates)]
        settings = TrackerSettings(segmentation=SegmentationSettings(enabled=False),
                                   wind=WindSearchSettings(max_force_deg=15.0, rounds=4))
        timer = StageTimer()
        posed = model.pose(x)
        best, ious = estimate_wind(model, cams, targets, posed, silhouette_ious(model, cams, targets, posed, timer),
                                   settings, timer)
        assert best.skirt.wind is not None and 0 < best.skirt.wind.force_deg <= 15.0
        assert np.nanmean(ious) > np.nanmean(silhouette_ious(model, cams, targets, posed, timer))
