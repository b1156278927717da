"""operators/filter_curves.py: filter keyed curves in place (zero-phase, keys stay on their frames)."""

from __future__ import annotations

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

from drapecap.adapters import custom_properties as props  # noqa: E402
from drapecap.adapters.animation import action_fcurves  # noqa: E402
from drapecap.adapters.rig_data import load_subject, read_chain_pose  # noqa: E402
from drapecap.core.filtering import min_run_length  # noqa: E402
from drapecap.core.tracker.metrics import chain_angles_deg  # noqa: E402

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
        conf = f'["{props.CONFIDENCE}"][0]'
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
