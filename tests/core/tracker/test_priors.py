"""core/tracker/priors.py: the temporal prior with the neutral pulls folded in."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.tracker.priors import prior_weights, tracking_prior
from drapecap.core.tracker.settings import PriorSettings, TrackerSettings

from ..kinematics.synthetic_chain import lower_body
from .capsule_scene import capsule_model, skirted
from .test_pelvis_tilt import three_dof_ankles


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
