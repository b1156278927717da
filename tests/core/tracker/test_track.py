"""core/tracker: the whole silhouette tracker on a small synthetic capsule take (no Blender)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from drapecap.core.kinematics.twist import log_so3
from drapecap.core.tracker.timing import StageTimer
from drapecap.core.tracker.settings import (IcpSettings, SegmentationSettings, SkirtSettings, StartSearchSettings,
                                            TiltSearchSettings, TrackerSettings)
from drapecap.core.tracker.initialise import leg_grid, search_candidates, start_leg_configs
from drapecap.core.tracker.track import track

from .capsule_scene import backgrounds, capsule_model, high_fisheye_cameras, render, ring_cameras, walk_poses


PLATE_DIFFERENCE = TrackerSettings(segmentation=SegmentationSettings(enabled=False))  # no level set: fast


def dof_errors_deg(model, poses, truth, names):
    """(frames, len(names)) absolute errors of the named DoFs, degrees."""
    idx = [model.chain.layout.index(n) for n in names]
    return np.array([np.rad2deg(np.abs(p[idx] - t[idx])) for p, t in zip(poses, truth)])


def knee_errors_deg(model, poses, truth):
    return dof_errors_deg(model, poses, truth, ("shin.L:0", "shin.R:0"))


def hip_flexion_errors_deg(model, poses, truth):
    return dof_errors_deg(model, poses, truth, ("thigh.L:0", "thigh.R:0"))


def thigh_world_errors_deg(model, poses, truth):
    """(frames, 2) angle of the rotation between each thigh's tracked and true world orientation, degrees: the
    thighs' pose whatever the pelvis' tilt (which a hip's flexion is measured from)."""
    idx = [model.chain.joint_index(n) for n in ("thigh.L", "thigh.R")]

    def world(xs):
        return np.array([model.chain.forward(x).joint_transforms[idx, :3, :3] for x in xs])

    rel = np.einsum("fkji,fkjl->fkil", world(poses), world(truth))  # R_p^T R_t per frame and thigh
    return np.rad2deg(np.linalg.norm(log_so3(rel), axis=-1))


def rough_start(model, x, seed=0):
    """The truth moved by ~5 cm, ~5 deg at the root and ~10 deg at every joint: a user's rough posing."""
    rng = np.random.default_rng(seed)
    delta = np.concatenate([rng.normal(0, np.deg2rad(5), 3), rng.normal(0, 0.05, 3),
                            rng.normal(0, np.deg2rad(10), model.chain.n_dofs)])
    return model.chain.clamp(model.chain.retract(x, delta))


def track_walk_from_rough_start(cams, n_frames: int, seed: int = 0):
    """The capsule walk of ``n_frames`` seen by ``cams``, tracked without segmentation from a rough start:
    (results, (frames, 2) knee errors in degrees, (frames, C) IoUs)."""
    model = capsule_model()
    plates = backgrounds(cams)
    truth = walk_poses(model, n_frames)
    frames = {k + 1: render(model, cams, plates, x, seed=k) for k, x in enumerate(truth)}
    results = list(track(model, cams, lambda f: frames[f], list(frames), PLATE_DIFFERENCE,
                         plates=plates, start_pose=rough_start(model, truth[0], seed=seed)))
    assert [r.frame for r in results] == list(frames)
    err = knee_errors_deg(model, [r.pose for r in results], truth)
    return results, err, np.array([r.iou for r in results])


class TestTrack:
    def test_walk_from_a_rough_start(self):
        results, err, ious = track_walk_from_rough_start(ring_cameras(), 6)
        print("knee errors (deg):", np.round(err, 2).tolist(), "mean IoU", ious.mean())
        assert err.max() < 1.5
        assert ious.min() > 0.95
        assert all(set(r.timings) >= {"read", "segment", "silhouette", "correspond", "solve", "total"} for r in results)

    def test_walk_through_fisheye_lenses_from_high_cameras(self):
        _, err, ious = track_walk_from_rough_start(high_fisheye_cameras(), 4, seed=2)
        print("fisheye knee errors (deg):", np.round(err, 2).tolist(), "mean IoU", ious.mean())
        assert err.max() < 1.5
        assert ious.min() > 0.93

    def test_walk_with_level_set_segmentation(self):
        model = capsule_model()
        cams = ring_cameras()
        plates = backgrounds(cams)
        truth = walk_poses(model, 3)
        frames = {k + 1: render(model, cams, plates, x, seed=k) for k, x in enumerate(truth)}
        results = list(track(model, cams, lambda f: frames[f], list(frames), TrackerSettings(),
                             plates=plates, start_pose=rough_start(model, truth[0], seed=1)))
        err = knee_errors_deg(model, [r.pose for r in results], truth)
        print("knee errors with segmentation (deg):", np.round(err, 2).tolist())
        assert err.mean() < 3.0

    def test_stopping_early_keeps_yielded_frames(self):
        model = capsule_model()
        cams = ring_cameras()
        plates = backgrounds(cams)
        truth = walk_poses(model, 4)
        read = []

        def read_images(f):
            read.append(f)
            return render(model, cams, plates, truth[f - 1])

        settings = replace(PLATE_DIFFERENCE, icp=IcpSettings(iterations=2))
        gen = track(model, cams, read_images, [1, 2, 3, 4], settings,
                    plates=plates, start_pose=truth[0])
        first = next(gen)
        gen.close()
        assert first.frame == 1 and read == [1]


class TestFirstFrameTiltSearch:
    def test_first_frame_fits_search_the_tilt_at_their_own_step(self, monkeypatch):
        # the first frame's fits search the pelvis tilt with ``first_tilt_search_deg`` (None: with
        # ``tilt_search_deg``), the frames tracked after it with ``tilt_search_deg``
        import drapecap.core.tracker.track as track_module

        model = capsule_model()
        cams = ring_cameras()
        plates = backgrounds(cams)
        truth = walk_poses(model, 3)
        frames = {k + 1: render(model, cams, plates, x) for k, x in enumerate(truth)}
        seen = []
        track_frame = track_module.track_frame

        def recording(model, cameras, images, plates, frame, x, settings, *args, **kwargs):
            seen.append((frame, settings.tilt.search_deg))
            return track_frame(model, cameras, images, plates, frame, x, settings, *args, **kwargs)

        monkeypatch.setattr(track_module, "track_frame", recording)
        base = TrackerSettings(segmentation=SegmentationSettings(enabled=False), icp=IcpSettings(iterations=2),
                               start=StartSearchSettings(icp_factor=1),
                               tilt=TiltSearchSettings(search_deg=0.0))
        for first, expected in ((8.0, 8.0), (None, 0.0)):
            seen.clear()
            settings = replace(base, tilt=replace(base.tilt, first_search_deg=first))
            list(track(model, cams, lambda f: frames[f], list(frames), settings,
                       plates=plates, start_pose=truth[0]))
            assert seen == [(1, expected), (1, expected), (2, 0.0), (3, 0.0)]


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


class TestTrackCancel:
    def test_cancel_while_starts_undecided_yields_the_best_so_far(self):
        from drapecap.core.jobs import CancelRequested, Pending

        model = capsule_model()
        cams = ring_cameras()
        plates = backgrounds(cams)
        truth = walk_poses(model, 4)
        frames = {k + 1: render(model, cams, plates, x, seed=k) for k, x in enumerate(truth)}
        # decide only after 4 frames: the first frames are pending
        # (the first frame's masks are confirmed by one later frame: frame 2 in both runs compared below)
        settings = TrackerSettings(segmentation=SegmentationSettings(enabled=False),
                                   icp=IcpSettings(iterations=3, samples=0),
                                   start=StartSearchSettings(min_frames=4, max_frames=4, vote_frames=1))
        gen = track(model, cams, lambda f: frames[f], list(frames), settings, plates=plates, report_pending=True)
        seen = []
        while not seen or seen[-1].step < 2:
            seen.append(next(gen))
        # the first frame's search ticks, then each frame tracked while the two starts are undecided
        assert all(isinstance(p, Pending) for p in seen)
        assert [p.step for p in seen if "hypotheses" in p.note] == [1, 2]
        assert sum("search" in p.note for p in seen) > 10
        flushed = [gen.throw(CancelRequested())] + list(gen)
        assert [r.frame for r in flushed] == [1, 2]
        # the same frames as a take that ended after frame 2 (the starts undecided then too)
        ended = list(track(model, cams, lambda f: frames[f], [1, 2], settings, plates=plates))
        for a, b in zip(flushed, ended):
            np.testing.assert_array_equal(a.pose, b.pose)
