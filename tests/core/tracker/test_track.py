"""core/tracker/track.py: the whole silhouette tracker on small synthetic capsule takes (no Blender), with
and without the skirt."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from drapecap.core.tracker.settings import (IcpSettings, SegmentationSettings, SkirtSettings, StartSearchSettings,
                                            TiltSearchSettings, TrackerSettings)
from drapecap.core.tracker.track import track
from drapecap.core.tracker.wind_search import wind_from, wind_heading

from .capsule_scene import (backgrounds, capsule_model, capsule_only, high_fisheye_cameras, hip_flexion_errors_deg,
                            knee_errors_deg, render, render_skirted, ring_cameras, rough_start, skirted,
                            thigh_world_errors_deg, walk_poses)


PLATE_DIFFERENCE = TrackerSettings(segmentation=SegmentationSettings(enabled=False))  # no level set: fast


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


class TestTrackWithSkirt:
    def test_cloth_model_tracks_a_skirted_walk(self):
        # A skirt to just above the knees: the capsule subject has no torso, so with its knees hidden too the
        # hips are not determined (measured with the 0.5 m skirt: hip flexion 30-50 deg off in 4 frames even from
        # the true start, with or without the hip-rotation prior; knee errors 2-28 deg depending on the start).
        model = skirted(capsule_model(), length=0.35)
        cams = ring_cameras()
        plates = backgrounds(cams)
        truth = walk_poses(model, 4)
        wind = wind_from(20.0, 12.0)
        frames = {k + 1: render_skirted(model, cams, plates, x, wind, seed=k) for k, x in enumerate(truth)}
        # The footage here is rendered from the kinematic draping itself, so its free waist cloth is exact and
        # carries full weight (the default's 0.2 is for physical cloth, which swings where the draping does not;
        # measured on the 0.5 m skirt: knee 13.3 deg with 0.2, 5.1 with 0.5, 1.9 with full weight).
        settings = TrackerSettings(segmentation=SegmentationSettings(enabled=False), icp=IcpSettings(iterations=6),
                                   skirt=SkirtSettings(waist_weight=None))
        start = rough_start(model, truth[0])
        results = list(track(model, cams, lambda f: frames[f], list(frames), settings, plates=plates,
                             start_pose=start))
        err = knee_errors_deg(model, [r.pose for r in results], truth)
        hip_err = hip_flexion_errors_deg(model, [r.pose for r in results], truth)
        thigh_err = thigh_world_errors_deg(model, [r.pose for r in results], truth)
        iou = np.array([r.iou for r in results])
        bare = list(track(capsule_only(model), cams, lambda f: frames[f], list(frames), settings, plates=plates,
                          start_pose=start))
        bare_err = knee_errors_deg(model, [r.pose for r in bare], truth)
        bare_thigh_err = thigh_world_errors_deg(model, [r.pose for r in bare], truth)
        bare_iou = np.array([r.iou for r in bare])
        print("cloth model: knee errors (deg)", np.round(err, 2).tolist(), "thighs", np.round(thigh_err, 1).tolist(),
              "hip flexion", np.round(hip_err, 1).tolist(), "IoU", iou.mean().round(3),
              "| without: ", np.round(bare_err, 2).tolist(), "thighs", np.round(bare_thigh_err, 1).tolist(),
              "IoU", bare_iou.mean().round(3),
              "| winds", [(round(wind_heading(r.skirt.wind)), r.skirt.wind.force_deg) if r.skirt.wind else None
                          for r in results])
        assert all(r.skirt is not None for r in results)
        # The thighs are scored in world space: the capsule has no torso, so the pelvis' tilt - and a hip's
        # flexion, measured from it - is seen only through the skirt's waist and is not determined (measured
        # over rough starts 0-3 and 6 or 10 rounds, covered-body weight 0 or 0.5: hip flexion 0.9-27 deg off on
        # average while the thighs' world orientation is 0.9-2.3 deg off, one start 6.8). Measured here: knee
        # 1.00 deg, thighs 1.6 deg mean with the cloth model; without it the knees (in view) are as good but the
        # thighs are dragged out to the skirt's outline (13 deg, up to 33).
        assert err.mean() < 5.0
        assert thigh_err.mean() < 3.0
        assert bare_thigh_err.mean() > 3 * thigh_err.mean()
        assert iou.mean() > bare_iou.mean() + 0.03
        assert all(r.timings.get("drape", 0) > 0 for r in results)


class TestMirroredThighStarts:
    def test_a_start_with_a_thigh_on_the_wrong_side_is_mirrored(self, monkeypatch):
        """The first frame's search found the pose but for the left thigh, forward where the truth's is behind (a
        skirt hiding the knees fits both); each found start's fit with a thigh mirrored is one more start."""
        import drapecap.core.tracker.track as track_module
        from drapecap.core.jobs import Pending
        from drapecap.core.tracker.leg_mirror import mirrored_thigh

        model = skirted(capsule_model(), length=0.42)
        cams = ring_cameras()
        plates = backgrounds(cams)
        truth = walk_poses(model, 9)[6:]  # left thigh 23 deg behind, right 23 forward at the first
        frames = {k + 1: render_skirted(model, cams, plates, x, wind_from(20.0, 12.0), seed=k)
                  for k, x in enumerate(truth)}
        start = mirrored_thigh(model.chain, truth[0], "L")

        def search(*args, **kwargs):
            yield
            return [start]

        monkeypatch.setattr(track_module, "search_candidates", search)
        settings = TrackerSettings(segmentation=SegmentationSettings(enabled=False),
                                   icp=IcpSettings(iterations=6, samples=0),
                                   skirt=SkirtSettings(waist_weight=None),
                                   start=StartSearchSettings(consistent_masks=False))
        out = list(track(model, cams, lambda f: frames[f], list(frames), settings, plates=plates,
                         report_pending=True))
        automatic = [r for r in out if not isinstance(r, Pending)]
        notes = [p.note for p in out if isinstance(p, Pending) and "fitted" in p.note]
        given = list(track(model, cams, lambda f: frames[f], list(frames), settings, plates=plates, start_pose=start))
        err = thigh_world_errors_deg(model, [r.pose for r in automatic], truth)
        given_err = thigh_world_errors_deg(model, [r.pose for r in given], truth)
        print("thigh errors (deg) with the mirrored starts", err.round(1).tolist(), "from the start pose alone",
              given_err.round(1).tolist())
        assert notes == ["fitted start pose 1 of 1", "fitted start pose 1 of 2", "fitted start pose 2 of 2"]
        # the mirrored left thigh, measured 0.4-0.9 deg (0.4-1.3 at pelvis_rim_weight 3, 0.6-2.3 at 1 and 4); a start
        # pose is the user's and is not mirrored: the left thigh 43-51 deg off
        assert err[:, 0].max() < 4.0
        assert given_err[:, 0].min() > 20.0
        # the right thigh, the same in every start and under the skirt, is poorly set in this scene whether or not
        # the mirrored starts run: 2.2-7.5 deg with them, 4.8-7.4 from the start pose alone (2.8-5.7 with them at
        # pelvis_rim_weight 3, 2.2-8.6 at 6 with 10 ICP rounds)
        assert err[:, 1].max() < 10.0
