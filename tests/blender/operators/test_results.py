"""operators/results.py: filter keyed curves in place, BVH round trip keeps knee flexion, angles CSV."""

from __future__ import annotations

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

from drapecap.core.filtering import min_run_length  # noqa: E402
from drapecap.core.take import read_angles_csv  # noqa: E402
from drapecap.core.tracker.metrics import chain_angles_deg  # noqa: E402
from drapecap.operators.results import action_fcurves, tracked_frames  # noqa: E402
from drapecap.operators.rig_data import load_subject, read_chain_pose  # noqa: E402
from drapecap.operators.track import PROP_CONFIDENCE  # noqa: E402

from ..conftest import keyed_walk as shared_keyed_walk  # noqa: E402

FIRST, N = 1, 40  # a 40-frame walk keyed on frames 1..40 at 60 fps


def keyed_walk(scene, n: int = N) -> bpy.types.Object:
    """The generator's armature keyed with the procedural walk, with a confidence key on every frame."""
    return shared_keyed_walk(scene, n)


def curve_keys(obj) -> dict[str, np.ndarray]:
    """data_path[index] -> (K, 2) keyframe (frame, value)."""
    return {f"{fc.data_path}[{fc.array_index}]": np.array([tuple(k.co) for k in fc.keyframe_points])
            for fc in action_fcurves(obj)}


def knee_angles(arm, frames) -> np.ndarray:
    subject, _ = load_subject(arm)
    poses = np.array([read_chain_pose(arm, subject, frame=f) for f in frames])
    a = chain_angles_deg(subject, poses)
    return np.stack([a["knee_flexion_L"], a["knee_flexion_R"]], axis=1)


def add_jitter(arm, seed: int, scale: float) -> None:
    rng = np.random.default_rng(seed)
    for fc in action_fcurves(arm):
        if fc.data_path.startswith("pose.bones") and "rotation" in fc.data_path:
            for k in fc.keyframe_points:
                k.co[1] += rng.normal(scale=scale)
            fc.update()


class TestFilterCurves:
    def test_keeps_frames_and_confidence_and_removes_jitter(self, scene):
        arm = keyed_walk(scene)
        frames = list(range(FIRST, FIRST + N))
        clean = knee_angles(arm, frames)
        add_jitter(arm, seed=3, scale=0.01)
        noisy = knee_angles(arm, frames)
        before = curve_keys(arm)
        assert bpy.ops.drapecap.filter_curves(armature=arm.name, cutoff_hz=6.0) == {"FINISHED"}
        after = curve_keys(arm)
        assert after.keys() == before.keys()
        for path, keys in before.items():
            assert np.array_equal(after[path][:, 0], keys[:, 0]), path  # same frames, no new keys
        conf = f'["{PROP_CONFIDENCE}"][0]'
        assert np.array_equal(after[conf], before[conf])
        changed = [p for p in before if p != conf and not np.allclose(after[p][:, 1], before[p][:, 1])]
        assert any("shin.L" in p for p in changed)
        q = np.stack([after[f'pose.bones["shin.L"].rotation_quaternion[{i}]'][:, 1] for i in range(4)], axis=1)
        assert np.allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-6)
        smooth = knee_angles(arm, frames)
        err_noisy = np.abs(noisy - clean)[5:-5].mean()
        err_smooth = np.abs(smooth - clean)[5:-5].mean()
        print(f"knee error vs the clean walk: jittered {err_noisy:.2f} deg, filtered {err_smooth:.2f} deg")
        assert err_smooth < 0.5 * err_noisy

    def test_gap_splits_runs_and_short_run_is_kept(self, scene):
        arm = keyed_walk(scene)
        add_jitter(arm, seed=4, scale=0.01)
        short = min_run_length() - 1
        cut = FIRST + N - short  # frames cut-2, cut-1 removed: the last run is one frame too short to filter
        for fc in action_fcurves(arm):
            for f in (cut - 1, cut - 2):
                fc.keyframe_points.remove(next(k for k in fc.keyframe_points if k.co[0] == f))
        before = curve_keys(arm)
        bpy.ops.drapecap.filter_curves(armature=arm.name, cutoff_hz=6.0)
        after = curve_keys(arm)
        for path, keys in before.items():
            assert np.array_equal(after[path][:, 0], keys[:, 0])
            tail = keys[:, 0] >= cut
            assert np.count_nonzero(tail) == short
            assert np.array_equal(after[path][tail], keys[tail]), path
        path = 'pose.bones["thigh.L"].rotation_quaternion[1]'
        assert not np.allclose(after[path][:10, 1], before[path][:10, 1])

    def test_euler_curves_filtered_per_channel(self, scene):
        arm = keyed_walk(scene)
        pb = arm.pose.bones["thigh.L"]
        pb.rotation_mode = "XZY"
        frames = np.arange(FIRST, FIRST + N)
        clean = 0.5 * np.sin(2 * np.pi * frames / 60.0)  # 1 Hz, rad
        noisy = clean + np.random.default_rng(5).normal(scale=0.02, size=N)
        for f, v in zip(frames, noisy):
            pb.rotation_euler = (v, 0.1, -0.2)
            pb.keyframe_insert("rotation_euler", frame=int(f))
        bpy.ops.drapecap.filter_curves(armature=arm.name, cutoff_hz=6.0)
        keys = curve_keys(arm)
        x = keys['pose.bones["thigh.L"].rotation_euler[0]']
        assert np.array_equal(x[:, 0], frames)
        # white noise keeps about sqrt(cut-off / Nyquist) = sqrt(6 / 30) = 0.45 of its amplitude
        assert np.abs(x[5:-5, 1] - clean[5:-5]).mean() < 0.6 * np.abs(noisy - clean)[5:-5].mean()
        assert np.allclose(keys['pose.bones["thigh.L"].rotation_euler[1]'][:, 1], 0.1, atol=1e-6)

    def test_bad_input(self, scene):
        arm = keyed_walk(scene, n=5)
        before = curve_keys(arm)
        with pytest.raises(RuntimeError, match="Nyquist"):
            bpy.ops.drapecap.filter_curves(armature=arm.name, cutoff_hz=40.0)
        with pytest.raises(RuntimeError, match="no object named 'nope'"):
            bpy.ops.drapecap.filter_curves(armature="nope", cutoff_hz=6.0)
        empty = bpy.data.objects.new("bare", bpy.data.armatures.new("bare"))
        scene.collection.objects.link(empty)
        with pytest.raises(RuntimeError, match="'bare' has no keyed pose-bone"):
            bpy.ops.drapecap.filter_curves(armature="bare", cutoff_hz=6.0)
        fc = next(fc for fc in action_fcurves(arm) if fc.data_path == 'pose.bones["shin.R"].rotation_quaternion'
                  and fc.array_index == 2)
        fc.keyframe_points.remove(fc.keyframe_points[1])
        with pytest.raises(RuntimeError, match=r"bone 'shin.R', rotation_quaternion: .*different frames"):
            bpy.ops.drapecap.filter_curves(armature=arm.name, cutoff_hz=6.0)
        after = curve_keys(arm)
        assert all(np.array_equal(after[p], before[p]) for p in after if "shin.R" not in p)


class TestExportBvh:
    def test_round_trip_keeps_knee_flexion(self, scene, tmp_path):
        arm = keyed_walk(scene, n=20)
        frames = list(range(FIRST, FIRST + 20))
        original = knee_angles(arm, frames)
        path = tmp_path / "walk.bvh"
        assert bpy.ops.drapecap.export_bvh(armature=arm.name, filepath=str(path)) == {"FINISHED"}
        assert path.is_file() and not list(tmp_path.glob(".partial-*"))
        names = set(bpy.data.objects.keys())
        bpy.ops.import_anim.bvh(filepath=str(path), frame_start=FIRST, axis_forward="Y", axis_up="Z",
                                rotate_mode="NATIVE")
        (imported,) = [bpy.data.objects[n] for n in set(bpy.data.objects.keys()) - names]
        assert imported.type == "ARMATURE" and imported is not arm
        back = knee_angles(imported, frames)
        err = np.abs(back - original)
        print(f"BVH round trip knee flexion error: max {err.max():.2e} deg over {len(frames)} frames")
        assert np.ptp(original) > 30.0  # the walk really bends the knees
        assert err.max() < 0.5

    def test_frame_range_and_bad_path(self, scene, tmp_path):
        arm = keyed_walk(scene, n=6)
        other = bpy.data.objects.new("other", None)
        scene.collection.objects.link(other)
        other.select_set(True)
        arm.select_set(False)
        bpy.context.view_layer.objects.active = other
        scene.frame_set(5)
        path = tmp_path / "part"  # the extension is added
        bpy.ops.drapecap.export_bvh(armature=arm.name, filepath=str(path), frame_start=2, frame_end=4)
        text = (tmp_path / "part.bvh").read_text()
        assert "Frames: 3" in text and 'JOINT shin.L' in text
        assert scene.frame_current == 5
        assert bpy.context.view_layer.objects.active == other and other.select_get() and not arm.select_get()
        with pytest.raises(RuntimeError, match="does not exist"):
            bpy.ops.drapecap.export_bvh(armature=arm.name, filepath=str(tmp_path / "no" / "x.bvh"))
        with pytest.raises(RuntimeError, match="is empty"):
            bpy.ops.drapecap.export_bvh(armature=arm.name, filepath=str(path), frame_start=5, frame_end=3)

    def test_exports_from_pose_mode(self, scene, tmp_path):
        arm = keyed_walk(scene, n=4)
        bpy.context.view_layer.objects.active = arm
        bpy.ops.object.mode_set(mode="POSE")
        path = tmp_path / "pose.bvh"
        assert bpy.ops.drapecap.export_bvh(armature=arm.name, filepath=str(path)) == {"FINISHED"}
        assert "Frames: 4" in path.read_text()
        assert arm.mode == "POSE"


@pytest.fixture(scope="module")
def tracked_take(tmp_path_factory, registered):
    """3 tracked frames of a tiny synthetic walk (160x120, no skirt): (take spec, first frame, last frame)."""
    import argparse

    from drapecap.cli.track import prepare_scene, resolve_inputs
    from drapecap.sample_scenes import generate_tiny_take

    take = generate_tiny_take(tmp_path_factory.mktemp("results") / "walk", motion="walk", frames=3, size=(160, 120),
                              skirt=False, distortion=False, preroll=6)
    spec = resolve_inputs(argparse.Namespace(take=str(take)))
    return spec, prepare_scene


class TestTrackedTakeExport:
    def test_bvh_of_a_tracked_take_keeps_knee_flexion(self, tracked_take, tmp_path):
        spec, prepare_scene = tracked_take
        a, b = prepare_scene(spec)
        assert bpy.ops.drapecap.track(armature=spec["armature"], body=spec["body"], icp_iterations=2) == {"FINISHED"}
        arm = bpy.data.objects[spec["armature"]]
        frames = tracked_frames(arm)
        assert frames == list(range(a, b + 1))
        original = knee_angles(arm, frames)
        path = tmp_path / "tracked.bvh"
        bpy.ops.drapecap.export_bvh(armature=arm.name, filepath=str(path), frame_start=a, frame_end=b)
        names = set(bpy.data.objects.keys())
        bpy.ops.import_anim.bvh(filepath=str(path), frame_start=a, axis_forward="Y", axis_up="Z")
        (imported,) = [bpy.data.objects[n] for n in set(bpy.data.objects.keys()) - names]
        err = np.abs(knee_angles(imported, frames) - original)
        print(f"tracked take, BVH round trip knee flexion error: max {err.max():.2e} deg; knees "
              f"{np.round(original, 1).tolist()} deg")
        assert err.max() < 0.5
        csv = tmp_path / "angles.csv"
        assert bpy.ops.drapecap.export_angles_csv(armature=arm.name, filepath=str(csv)) == {"FINISHED"}
        got_frames, cols = read_angles_csv(csv)
        assert got_frames.tolist() == frames
        assert np.allclose(cols["knee_flexion_R"], original[:, 1], atol=1e-9)
        assert bpy.ops.drapecap.filter_curves(armature=arm.name, cutoff_hz=6.0) == {"FINISHED"}
        assert np.allclose(knee_angles(arm, frames), original, atol=1e-9)  # 3 frames: too short, left as they are


class TestExportAnglesCsv:
    def test_writes_tracked_frames_only(self, scene, tmp_path):
        arm = keyed_walk(scene, n=8)
        fc = next(fc for fc in action_fcurves(arm) if fc.data_path == f'["{PROP_CONFIDENCE}"]')
        fc.keyframe_points.remove(next(k for k in fc.keyframe_points if k.co[0] == 4))  # frame 4 not tracked
        frames = tracked_frames(arm)
        assert frames == [1, 2, 3, 5, 6, 7, 8]
        path = tmp_path / "angles.csv"
        assert bpy.ops.drapecap.export_angles_csv(armature=arm.name, filepath=str(path)) == {"FINISHED"}
        got_frames, cols = read_angles_csv(path)
        assert got_frames.tolist() == frames
        assert np.allclose(cols["time_s"], (np.array(frames) - 1) / 60.0)
        want = knee_angles(arm, frames)
        assert np.allclose(cols["knee_flexion_L"], want[:, 0], atol=1e-9)
        assert np.all(np.isnan(cols["knee_adduction_L"]))
        truth = generator_angles(arm, frames)  # the generator's rig has the convention's bone frames
        for column in ("pelvis_x", "pelvis_y", "pelvis_z", "pelvis_yaw", "pelvis_tilt", "pelvis_list",
                       "knee_flexion_R", "hip_flexion_L", "hip_abduction_R", "ankle_dorsiflexion_L"):
            assert np.allclose(cols[column], truth[column], atol=1e-4), column

    def test_needs_tracked_frames(self, scene, tmp_path):
        from drapecap.sample_scenes.anthropometry import Anthropometry
        from drapecap.sample_scenes.subject import build_armature

        arm = build_armature(Anthropometry(), scene.collection)
        with pytest.raises(RuntimeError, match="has no tracked frames"):
            bpy.ops.drapecap.export_angles_csv(armature=arm.name, filepath=str(tmp_path / "a.csv"))
        assert not (tmp_path / "a.csv").exists()


def generator_angles(arm, frames) -> dict[str, np.ndarray]:
    """core.angles.body_angles of the generator's armature (bones in the convention's frames) per frame."""
    from drapecap.core.angles import body_angles
    from drapecap.sample_scenes.subject import bone_world_matrices

    rows = []
    for f in frames:
        bpy.context.scene.frame_set(f)
        rows.append(body_angles(bone_world_matrices(arm.evaluated_get(bpy.context.evaluated_depsgraph_get()))))
    return {c: np.array([r[c] for r in rows]) for c in rows[0]}
