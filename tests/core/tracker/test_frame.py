"""core/tracker/frame.py: segmentations kept near the previous plate differences; the tracking prior."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.tracker.frame import StageTimer, plate_differences, prior_weights, segment_all, tracking_prior
from drapecap.core.tracker.settings import TrackerSettings

from .capsule_scene import backgrounds, capsule_model, render, ring_cameras
from .test_skirt_tracking import skirted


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
        settings = TrackerSettings(segment=False, transient_filter=True)
        boxed = self.with_box(images)
        plain = segment_all(model, cams, boxed, plates, posed, settings, StageTimer())
        assert plain[0].mask[5:45, 5:45].all()  # the plate difference sees the box
        previous = plate_differences(images, plates)
        cut = segment_all(model, cams, boxed, plates, posed, settings, StageTimer(), previous)
        assert not cut[0].mask[5:45, 5:45].any()
        for a, b in zip(plain[1:], cut[1:]):
            np.testing.assert_array_equal(a.mask, b.mask)  # the subject stays where it was
        subject = plain[0].mask.copy()
        subject[5:45, 5:45] = False
        np.testing.assert_array_equal(cut[0].mask, subject)

    def test_off_keeps_the_box(self):
        model, cams, plates, x, images = self.scene()
        settings = TrackerSettings(segment=False, transient_filter=False)
        previous = plate_differences(images, plates)
        out = segment_all(model, cams, self.with_box(images), plates, model.pose(x), settings, StageTimer(), previous)
        assert out[0].mask[5:45, 5:45].all()

    def test_without_plates_there_is_nothing_to_compare(self):
        assert plate_differences([np.zeros((4, 4, 3), np.uint8)], None) is None


class TestTrackingPrior:
    def test_without_the_neutral_pull_it_is_the_temporal_prior(self):
        model = capsule_model()
        pull = np.linspace(-0.3, 0.4, model.chain.layout.size)
        prior = tracking_prior(model, TrackerSettings(hip_rotation_neutral_weight=0.0), pull)
        np.testing.assert_array_equal(prior.pose, pull)
        np.testing.assert_array_equal(prior.weights, prior_weights(model, TrackerSettings()))

    def test_the_two_pulls_combine_into_one(self):
        model = skirted(capsule_model())
        pull = np.zeros(model.chain.layout.size)
        pull[8], pull[14], pull[9] = 0.3, -0.2, 0.5
        settings = TrackerSettings(prior_angle_weight=10.0, hip_rotation_neutral_weight=30.0)
        prior = tracking_prior(model, settings, pull)
        # 10 (x - 0.3)^2 + 30 x^2 = 40 (x - 0.075)^2 + const
        assert prior.pose[8] == pytest.approx(0.075)
        assert prior.pose[14] == pytest.approx(-0.05)
        assert prior.weights[8] == prior.weights[14] == pytest.approx(40.0)
        assert prior.pose[9] == 0.5 and prior.weights[9] == 10.0  # the knee keeps its temporal pull only
        assert pull[8] == 0.3  # the caller's pose is not changed

    def test_only_with_a_skirt(self):
        model = capsule_model()  # thighs in view: no neutral pull
        pull = np.full(model.chain.layout.size, 0.3)
        prior = tracking_prior(model, TrackerSettings(hip_rotation_neutral_weight=30.0), pull)
        np.testing.assert_array_equal(prior.pose, pull)

    def test_no_weight_at_all_is_no_prior(self):
        model = capsule_model()
        settings = TrackerSettings(prior_angle_weight=0.0, prior_root_rotation_weight=0.0, prior_root_weight=0.0)
        assert tracking_prior(model, settings, np.zeros(model.chain.layout.size)) is None
