"""core/tracker/frame.py: segmentations kept near the previous plate differences; the tracking prior."""

from __future__ import annotations

import numpy as np

from drapecap.core.segmentation import foreground_masks
from drapecap.core.tracker.frame import segment_all
from drapecap.core.tracker.settings import SegmentationSettings, TrackerSettings
from drapecap.core.tracker.timing import StageTimer

from .capsule_scene import backgrounds, capsule_model, render, ring_cameras


class TestSegmentAllTransientFilter:
    def scene(self):
        model = capsule_model()
        cams = ring_cameras()
        plates = backgrounds(cams)
        x = model.chain.rest_pose()
        images = render(model, cams, plates, x)
        return model, cams, plates, x, images

    def with_box(self, images):
        out = [im.copy() for im in images]
        out[0][5:45, 5:45] = 250  # a box in the first view only, away from the subject
        return out

    def test_a_box_of_one_frame_is_cut(self):
        model, cams, plates, x, images = self.scene()
        posed = model.pose(x)
        settings = TrackerSettings(segmentation=SegmentationSettings(enabled=False, transient_filter=True))
        boxed = self.with_box(images)
        plain = segment_all(model, cams, boxed, plates, posed, settings, StageTimer())
        assert plain[0].mask[5:45, 5:45].all()  # the plate difference sees the box
        previous = foreground_masks(images, plates)
        cut = segment_all(model, cams, boxed, plates, posed, settings, StageTimer(), previous)
        assert not cut[0].mask[5:45, 5:45].any()
        for a, b in zip(plain[1:], cut[1:]):
            np.testing.assert_array_equal(a.mask, b.mask)  # the subject stays where it was
        subject = plain[0].mask.copy()
        subject[5:45, 5:45] = False
        np.testing.assert_array_equal(cut[0].mask, subject)

    def test_off_keeps_the_box(self):
        model, cams, plates, x, images = self.scene()
        settings = TrackerSettings(segmentation=SegmentationSettings(enabled=False, transient_filter=False))
        previous = foreground_masks(images, plates)
        out = segment_all(model, cams, self.with_box(images), plates, model.pose(x), settings, StageTimer(), previous)
        assert out[0].mask[5:45, 5:45].all()

    def test_without_plates_there_is_nothing_to_compare(self):
        assert foreground_masks([np.zeros((4, 4, 3), np.uint8)], None) is None
