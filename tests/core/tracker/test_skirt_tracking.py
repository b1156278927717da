"""core/tracker with the cloth model (paper §4): a capsule subject in a kinematically draped skirt."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from drapecap.core.cloth import Wind, skirt_from_measures
from drapecap.core.tracker.fit import skirt_row_weights
from drapecap.core.tracker.wind_search import wind_from, wind_heading
from drapecap.core.tracker.model import BodyModel
from drapecap.core.tracker.settings import (IcpSettings, SegmentationSettings, SkirtSettings, StartSearchSettings,
                                            TiltSearchSettings, TrackerSettings, WindSearchSettings)
from drapecap.core.tracker.skirt_model import ClothState, SkirtModel, pelvis_rest_frame
from drapecap.core.tracker.track import track

from .capsule_scene import backgrounds, capsule_model, ring_cameras, walk_poses
from .test_track import hip_flexion_errors_deg, knee_errors_deg, rough_start, thigh_world_errors_deg


def skirted(model: BodyModel, length: float = 0.5) -> BodyModel:
    """The capsule subject in a skirt from measures; the default length (0.5 m) hides the knees too."""
    grid = skirt_from_measures(0.85, 1.6, length, rings=12, columns=32, waist_height=-0.05)
    T = pelvis_rest_frame([0, 0, 1.0], [0, -1.0, 0], [0, 0, 1.0])
    skirt = SkirtModel.build(model.skin, model.faces, grid, T)
    return BodyModel(skin=model.skin, faces=model.faces, bone_of_joint=model.bone_of_joint, skirt=skirt)


def render_skirted(model: BodyModel, cameras, plates, x, wind: Wind | None, seed=0) -> list[np.ndarray]:
    """The legs and the skirt draped with ``wind`` filled flat over the plates, with pixel noise."""
    rng = np.random.default_rng(seed)
    posed = model.pose(x, ClothState(wind=wind))
    images = []
    for cam, plate in zip(cameras, plates):
        img = plate.astype(float).copy()
        img[model.renderer.render(posed.vertices, cam).mask] = [70, 90, 160]
        img += rng.normal(0, 3.0, img.shape)
        images.append(np.clip(img, 0, 255).astype(np.uint8))
    return images


def capsule_only(model: BodyModel) -> BodyModel:
    """The same body without the skirt (the cloth model off)."""
    return BodyModel(skin=model.skin, faces=model.faces, bone_of_joint=model.bone_of_joint)


class TestWindFrom:
    def test_heading_convention(self):
        np.testing.assert_allclose(wind_from(0.0, 10.0).direction, [0, 1, 0], atol=1e-12)  # towards the back
        np.testing.assert_allclose(wind_from(90.0, 10.0).direction, [-1, 0, 0], atol=1e-12)  # towards the right
        assert wind_from(45.0, 0.0) is None

    def test_round_trip(self):
        for h in (0.0, 30.0, 135.0, 271.5):
            assert abs(wind_heading(wind_from(h, 5.0)) - h) < 1e-9


class TestSkirtModelDrape:
    def test_particles_follow_the_joints_they_hang_from(self):
        model = skirted(capsule_model())
        x = walk_poses(model, 1)[0]
        posed = model.pose(x)
        skin, joints = posed.skirt.skin, posed.skirt.joints
        np.testing.assert_allclose(skin.pose_points(posed.fk), posed.skirt.points, atol=1e-9)
        names = [model.chain.joints[j].name for j in np.unique(joints)]
        assert "pelvis" in names and any(n.startswith("thigh") for n in names)
        # bending a knee moves no particle hanging from the pelvis
        y = x.copy()
        y[model.chain.layout.index("shin.L:0")] += 0.3
        moved = np.linalg.norm(skin.pose_points(model.chain.forward(y)) - posed.skirt.points, axis=1)
        assert np.all(moved[joints == model.chain.joint_index("pelvis")] < 1e-12)

    def test_warm_start_and_cache(self):
        model = skirted(capsule_model())
        x = walk_poses(model, 1)[0]
        a = model.pose(x)
        assert model.pose(x) is a  # same pose, same state: remembered
        b = model.pose(x, a.cloth)
        assert b is not a and b.skirt.result.iterations <= a.skirt.result.iterations


    def test_collision_body_kept_for_the_same_body(self):
        model = skirted(capsule_model())
        fk, V = model.posed(walk_poses(model, 1)[0])
        body = model.skirt.collision_body(V)
        assert model.skirt.collision_body(V.copy()) is body  # the wind trials of one pose
        moved = V.copy()
        moved[0, 2] += 0.01
        other = model.skirt.collision_body(moved)
        assert other is not body and np.array_equal(other.V, moved)

    def test_masks_of_wind_trials_on_one_pose(self):
        # the body's part of the mask is kept per pose: a wind trial re-drapes only the skirt
        model = skirted(capsule_model())
        cam = ring_cameras()[0]
        x = walk_poses(model, 1)[0]
        calm = model.pose(x)
        windy = model.pose(x, ClothState(wind=Wind(direction=np.array([0.0, 1.0, 0.0]), force_deg=25.0)))
        assert windy.fk is calm.fk  # the same pose is skinned once
        for posed in (calm, windy):
            np.testing.assert_array_equal(model.mask(posed, cam), model.renderer.render_mask(posed.vertices, cam))
        assert (model.mask(calm, cam) ^ model.mask(windy, cam)).sum() > 20
        y = x.copy()
        y[model.chain.layout.index("shin.L:0")] += 0.4  # another pose: its own body mask
        bent = model.pose(y)
        np.testing.assert_array_equal(model.mask(bent, cam), model.renderer.render_mask(bent.vertices, cam))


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


class TestEstimateWind:
    def test_force_stays_within_its_limit(self):
        from drapecap.core.correspondence import target_from_mask
        from drapecap.core.segmentation import foreground_mask
        from drapecap.core.tracker.fit import silhouette_ious
        from drapecap.core.tracker.timing import StageTimer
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


class TestSkirtRowWeights:
    def test_body_skirt_and_waist_rows(self):
        model = skirted(capsule_model())
        posed = model.pose(walk_poses(model, 1)[0])
        n = model.skin.n_vertices
        joints = posed.skirt.joints
        waist = int(np.flatnonzero(joints == model.skirt.root_joint)[0])
        leg = int(np.flatnonzero(joints != model.skirt.root_joint)[0])
        bound = model.skin.influence_joints[:, 0]
        pelvis = int(np.flatnonzero((bound == 0) & ~model.covered())[0])  # above the waistband
        shin = int(np.flatnonzero((bound == 2) & ~model.covered())[0])  # below the hem
        hip = int(np.flatnonzero((bound == 0) & model.covered())[0])
        upper_thigh = int(np.flatnonzero((bound == 1) & model.covered())[0])
        idx = np.array([shin, pelvis, hip, upper_thigh, n + waist, n + leg])
        w = skirt_row_weights(model, posed, idx, TrackerSettings(skirt=SkirtSettings(
            weight=0.7, waist_weight=0.2, pelvis_rim_weight=3.0, covered_body_weight=0.4)))
        np.testing.assert_array_equal(w, [1.0, 3.0, 0.4, 0.4, 0.2, 0.7])
        same = skirt_row_weights(model, posed, idx, TrackerSettings(skirt=SkirtSettings(
            weight=0.7, waist_weight=None, pelvis_rim_weight=1.0, covered_body_weight=None)))
        np.testing.assert_array_equal(same, [1.0, 1.0, 1.0, 1.0, 0.7, 0.7])

    def test_body_rows_weight_only_the_pelvis(self):
        model = skirted(capsule_model())
        posed = model.pose(walk_poses(model, 1)[0])
        settings = TrackerSettings(skirt=SkirtSettings(covered_body_weight=None))
        legs = np.flatnonzero(model.skin.influence_joints[:, 0] != 0)[:5]
        np.testing.assert_array_equal(skirt_row_weights(model, posed, legs, settings), np.ones(5))
        both = np.r_[legs, np.flatnonzero(model.skin.influence_joints[:, 0] == 0)[:2]]
        w = skirt_row_weights(model, posed, both,
                              replace(settings, skirt=replace(settings.skirt, pelvis_rim_weight=2.5)))
        np.testing.assert_array_equal(w, [1.0] * 5 + [2.5] * 2)


class TestCovered:
    def test_the_skirt_covers_hips_and_upper_thighs(self):
        model = skirted(capsule_model())  # waistband at 0.95 m, hem 0.5 m below it
        z = model.skin.rest_vertices[:, 2]
        covered = model.covered()
        assert covered.any() and not covered[(z > 0.96) | (z < 0.44)].any()
        assert covered[(z < 0.9) & (z > 0.5)].all()  # the skirt draped on the rest pose hangs around them
        assert not capsule_only(model).covered().any()

    def test_outside_the_tube_is_not_covered(self):
        model = skirted(capsule_model())
        skirt = model.skirt
        rest = skirt.grid.place(skirt.pelvis_rest)
        ring = rest[4]
        centre = ring.mean(axis=0)
        out = centre + 1.3 * (ring[0] - centre)  # beyond the ring, at its height: a hand beside the hip
        inside = centre + 0.7 * (ring[0] - centre)
        np.testing.assert_array_equal(skirt.covers(np.array([out, inside, centre + [0, 0, 0.1]])),
                                      [False, True, True])


class TestSearchPelvisTilt:
    def test_a_wrong_tilt_is_turned_back(self):
        from drapecap.core.correspondence import target_from_mask
        from drapecap.core.segmentation import foreground_mask
        from drapecap.core.correspondence import silhouette_error
        from drapecap.core.tracker.fit import silhouette_ious
        from drapecap.core.tracker.pelvis_tilt import search_pelvis_tilt, tilted
        from drapecap.core.tracker.timing import StageTimer

        model = skirted(capsule_model(), length=0.35)
        cams = ring_cameras()
        plates = backgrounds(cams)
        truth = walk_poses(model, 1)[0]
        images = render_skirted(model, cams, plates, truth, None)
        targets = [target_from_mask(foreground_mask(im, pl)) for im, pl in zip(images, plates)]
        timer = StageTimer()
        wrong = model.pose(model.chain.clamp(tilted(model.chain, truth, 12.0)))
        ious = silhouette_ious(model, cams, targets, wrong, timer)
        settings = TrackerSettings(segmentation=SegmentationSettings(enabled=False),
                                   tilt=TiltSearchSettings(search_deg=8.0, rounds=3))
        best, best_ious, _ = search_pelvis_tilt(model, cams, targets, wrong, ious, None, settings, timer)
        assert silhouette_error(best_ious) < silhouette_error(ious)
        # tilts tried: 12 - 8 = 4 deg, then 4 - 4 = 0: back to the truth's pelvis
        assert np.abs(best.x[:3] - truth[:3]).max() < np.abs(wrong.x[:3] - truth[:3]).max() / 2
