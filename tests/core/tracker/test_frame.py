"""core/tracker/frame.py: segmentations kept near the previous plate differences; the tracking prior."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.segmentation import foreground_masks
from drapecap.core.tracker.frame import segment_all
from drapecap.core.tracker.priors import prior_weights, tracking_prior
from drapecap.core.tracker.timing import StageTimer
from drapecap.core.tracker.settings import (PriorSettings, SegmentationSettings,
                                            TrackerSettings)

from ..kinematics.synthetic_chain import lower_body
from .capsule_scene import backgrounds, capsule_model, render, ring_cameras
from .test_pelvis_tilt import three_dof_ankles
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


class TestTrackingPrior:
    def test_without_the_neutral_pull_it_is_the_temporal_prior(self):
        model = capsule_model()
        pull = np.linspace(-0.3, 0.4, model.chain.layout.size)
        prior = tracking_prior(model, TrackerSettings(priors=PriorSettings(hip_rotation_neutral_weight=0.0)), pull)
        np.testing.assert_array_equal(prior.pose, pull)
        np.testing.assert_array_equal(prior.weights, prior_weights(model, TrackerSettings()))

    def test_the_two_pulls_combine_into_one(self):
        model = skirted(capsule_model())
        pull = np.zeros(model.chain.layout.size)
        pull[8], pull[14], pull[9] = 0.3, -0.2, 0.5
        settings = TrackerSettings(priors=PriorSettings(angle_weight=10.0, hip_rotation_neutral_weight=30.0))
        prior = tracking_prior(model, settings, pull)
        # 10 (x - 0.3)^2 + 30 x^2 = 40 (x - 0.075)^2 + const
        assert prior.pose[8] == pytest.approx(0.075)
        assert prior.pose[14] == pytest.approx(-0.05)
        assert prior.weights[8] == prior.weights[14] == pytest.approx(40.0)
        assert prior.pose[9] == 0.5 and prior.weights[9] == 10.0  # the knee keeps its temporal pull only
        assert pull[8] == 0.3  # the caller's pose is not changed

    def test_with_a_skirt_or_ankles_that_turn_the_toes(self):
        settings = TrackerSettings(priors=PriorSettings(angle_weight=10.0, hip_rotation_neutral_weight=30.0,
                                                        ankle_adduction_neutral_weight=0.0))
        turning = three_dof_ankles(lower_body()[0])
        pull = np.full(turning.layout.size, 0.3)
        bare, dressed = (tracking_prior(m, settings, pull) for m in (capsule_model(turning),
                                                                       skirted(capsule_model(turning))))
        np.testing.assert_array_equal(bare.pose, dressed.pose)
        np.testing.assert_array_equal(bare.weights, dressed.weights)
        assert bare.pose[8] == pytest.approx(0.075) and bare.weights[8] == 40.0

    def test_not_without_a_skirt_on_ankles_that_cannot_turn_the_toes(self):
        model = capsule_model()  # thighs in view, feet without adduction: nothing to trade the hip's rotation with
        pull = np.full(model.chain.layout.size, 0.3)
        prior = tracking_prior(model, TrackerSettings(priors=PriorSettings(hip_rotation_neutral_weight=30.0)), pull)
        np.testing.assert_array_equal(prior.pose, pull)

    @pytest.mark.parametrize("scale, neutral_at_10_deg", [(10.0, 15.0), (0.0, 30.0)])
    def test_the_ankles_adduction_pull_is_weaker_for_a_turned_foot(self, scale, neutral_at_10_deg):
        model = capsule_model(three_dof_ankles(lower_body()[0]))  # ankles' adduction: DoFs 11 and 18
        pull = np.zeros(model.chain.layout.size)
        pull[18], pull[17] = np.radians(10.0), 0.2
        settings = TrackerSettings(priors=PriorSettings(angle_weight=10.0, hip_rotation_neutral_weight=0.0,
                                                        ankle_adduction_neutral_weight=30.0,
                                                        ankle_adduction_neutral_scale_deg=scale))
        prior = tracking_prior(model, settings, pull)
        # a turn of 10 deg at scale 10 halves the pull: 10 (x - p)^2 + 15 x^2 = 25 (x - 10 p / 25)^2 + const
        assert prior.weights[18] == pytest.approx(10.0 + neutral_at_10_deg)
        assert prior.pose[18] == pytest.approx(10.0 * np.radians(10.0) / (10.0 + neutral_at_10_deg))
        assert prior.weights[11] == 40.0 and prior.pose[11] == 0.0  # a foot predicted straight: the full pull
        assert prior.pose[17] == 0.2 and prior.weights[17] == 10.0  # the ankle's flexion keeps its temporal pull

    def test_no_weight_at_all_is_no_prior(self):
        model = capsule_model()
        settings = TrackerSettings(priors=PriorSettings(angle_weight=0.0, root_rotation_weight=0.0, root_weight=0.0))
        assert tracking_prior(model, settings, np.zeros(model.chain.layout.size)) is None
