"""core/tracker/initialise.py: the first frame's search without a start pose."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from drapecap.core.tracker.initialise import leg_grid, search_candidates, start_leg_configs
from drapecap.core.tracker.settings import SegmentationSettings, SkirtSettings, StartSearchSettings, TrackerSettings
from drapecap.core.tracker.timing import StageTimer
from drapecap.core.tracker.track import track

from .capsule_scene import (backgrounds, capsule_model, hip_flexion_errors_deg, knee_errors_deg, render, ring_cameras,
                            walk_poses)


PLATE_DIFFERENCE = TrackerSettings(segmentation=SegmentationSettings(enabled=False))  # no level set: fast


def posed_scene(dofs: dict[str, float]):
    """The capsule subject in the first walk pose with the named DoFs set (radians), seen by the ring of
    cameras: model, cameras, plates, pose and its images."""
    model = capsule_model()
    cams = ring_cameras()
    plates = backgrounds(cams)
    x = walk_poses(model, 1, start_yaw_deg=-70.0)[0]
    for name, value in dofs.items():
        x[model.chain.layout.index(name)] = value
    return model, cams, plates, x, render(model, cams, plates, x)


def first_guesses(model, cams, images, plates, settings):
    """The first frame's search run to its end: its pose guesses, the better first."""
    search = search_candidates(model, cams, images, plates, settings, StageTimer())
    while True:
        try:
            next(search)
        except StopIteration as done:
            return done.value


class TestInitialPose:
    def test_standing_subject_found_without_a_start_pose(self):
        # standing, knees slightly bent
        model, cams, plates, x, images = posed_scene({"shin.L:0": 0.15, "shin.R:0": 0.15})
        guess = first_guesses(model, cams, images, plates, PLATE_DIFFERENCE)[0]
        guess_err = np.rad2deg(np.linalg.norm(model.chain.local(x, guess)[:3]))
        print("initial guess: root rotation error", guess_err)
        # the first frame of a track without a start pose refines that guess
        found = next(track(model, cams, lambda f: images, [1], PLATE_DIFFERENCE, plates=plates)).pose
        err = knee_errors_deg(model, [found], [x])
        yaw_err = np.rad2deg(np.linalg.norm(model.chain.local(x, found)[:3]))
        print("initial pose: knee error", err, "root rotation error", yaw_err)
        # Capsule legs show their heading only through the small feet: measured 1.7 deg here (6.6 while the
        # search's refinements ran 10 ICP rounds instead of the first frame's 30).
        assert yaw_err < 10.0 and err.max() < 2.0

    def test_subject_with_a_knee_lifted_high_found_without_a_start_pose(self):
        # a take may start with a leg far past the hip / knee grid: a lifted knee (hip 75, knee 110 deg; this
        # chain lifts the thigh forward with negative values of its DoF)
        model, cams, plates, x, images = posed_scene({"thigh.R:0": np.deg2rad(-75.0), "shin.R:0": np.deg2rad(110.0),
                                                      "thigh.L:0": 0.0, "shin.L:0": 0.15})
        found = next(track(model, cams, lambda f: images, [1], PLATE_DIFFERENCE, plates=plates)).pose
        knee = knee_errors_deg(model, [found], [x])
        hip = hip_flexion_errors_deg(model, [found], [x])
        print("lifted knee: knee errors", knee, "hip flexion errors", hip)
        # measured: knees 0.6 / 0.3, hips 5.7 / 5.5 (the capsule pelvis pitched; 5.1 / 4.8 while the refinements ran
        # 10 ICP rounds); without the raised-leg starts the search ended with the hips 26 / 48 deg off and the root
        # turned by 31 deg
        assert knee.max() < 3.0 and hip.max() < 8.0

    def test_search_refines_the_set_number_of_its_coarse_fits(self):
        # one tick per fit: every heading with each start leg configuration, the grid at the two best headings,
        # then the ``search_refined`` best coarse fits at full size (the 180-degree turn is not a tick)
        model, cams, plates, x, images = posed_scene({"shin.L:0": 0.15, "shin.R:0": 0.15})
        settings = TrackerSettings(segmentation=SegmentationSettings(enabled=False),
                                   start=StartSearchSettings(headings=(0.0, 180.0), hip_grid_deg=(0.0,),
                                                             knee_grid_deg=(5.0,), raised_legs_deg=(), refined=2))
        search = search_candidates(model, cams, images, plates, settings, StageTimer())
        ticks = 0
        while True:
            try:
                next(search)
            except StopIteration as done:
                guesses = done.value
                break
            ticks += 1
        assert ticks == 2 * len(start_leg_configs(0.0)) + 2 * len(leg_grid(model.chain, x, settings)) + 2
        assert len(guesses) == 2

    def test_search_fits_at_its_own_pelvis_weight(self, monkeypatch):
        # the first frame's search weights the pelvis' rim by ``search_pelvis_rim_weight`` (None: by
        # ``pelvis_rim_weight``, as the fits after it do)
        import drapecap.core.tracker.initialise as initialise_module

        model, cams, plates, x, images = posed_scene({"shin.L:0": 0.15, "shin.R:0": 0.15})
        seen = []
        fit = initialise_module.fit_to_targets

        def recording_fit(model, cameras, targets, x, prior, settings, timer):
            seen.append(settings.skirt.pelvis_rim_weight)
            return fit(model, cameras, targets, x, prior, settings, timer)

        monkeypatch.setattr(initialise_module, "fit_to_targets", recording_fit)
        base = TrackerSettings(segmentation=SegmentationSettings(enabled=False),
                               start=StartSearchSettings(headings=(0.0,), hip_grid_deg=(0.0,), knee_grid_deg=(5.0,),
                                                         raised_legs_deg=(), refined=1),
                               skirt=SkirtSettings(pelvis_rim_weight=6.0))
        for search_weight, expected in ((2.5, 2.5), (None, 6.0)):
            seen.clear()
            settings = replace(base, start=replace(base.start, pelvis_rim_weight=search_weight))
            first_guesses(model, cams, images, plates, settings)
            assert seen and set(seen) == {expected}


class TestLegGrid:
    def test_grid_then_each_raised_leg_on_either_side(self):
        model = capsule_model()
        lay = model.chain.layout
        x = model.chain.rest_pose()
        # this chain's hip flexion DoF runs from -126 to +34 deg: +70 is clamped to its limit
        settings = TrackerSettings(start=StartSearchSettings(hip_grid_deg=(0.0, 20.0), knee_grid_deg=(5.0,),
                                                             raised_legs_deg=((70.0, 100.0),)))
        starts = leg_grid(model.chain, x, settings)
        assert len(starts) == 2 * 2 + 4
        names = ["thigh.L:0", "shin.L:0", "thigh.R:0", "shin.R:0"]
        got = [np.round(np.rad2deg([s[lay.index(n)] for n in names]), 4).tolist() for s in starts[-4:]]
        assert got == [[34.3775, 100.0, 0.0, 5.0], [0.0, 5.0, 34.3775, 100.0],
                       [-70.0, 100.0, 0.0, 5.0], [0.0, 5.0, -70.0, 100.0]]
        no_raised = leg_grid(model.chain, x, TrackerSettings(start=StartSearchSettings(
            hip_grid_deg=(0.0, 20.0), knee_grid_deg=(5.0,), raised_legs_deg=())))
        assert len(no_raised) == 4
