"""operators/report.py: plot + report of a keyed armature against a known truth, of a tracked take, bad input."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

from drapecap.core.take import read_angles_csv, write_angles_csv  # noqa: E402

from ..conftest import keyed_walk as shared_keyed_walk  # noqa: E402

FILES = ["angles.png", "report.md", "report.json"]


def keyed_walk(scene, n: int) -> bpy.types.Object:
    """The walk keyed on frames 1..n; confidence 0.5 + 0.01 f and silhouette error 0.2 keyed on every frame
    but 4 (frame 4 not tracked)."""
    return shared_keyed_walk(scene, n, tracked=[f for f in range(1, n + 1) if f != 4], error=0.2)


class TestExportReport:
    def test_plot_and_report_against_a_known_truth(self, scene, tmp_path):
        arm = keyed_walk(scene, n=12)
        exact = tmp_path / "exact.csv"
        assert bpy.ops.drapecap.export_angles_csv(armature=arm.name, filepath=str(exact)) == {"FINISHED"}
        frames, cols = read_angles_csv(exact)
        cols.pop("time_s")
        cols["knee_flexion_L"] = cols["knee_flexion_L"] + np.where(np.isin(frames, [6, 7]), 12.0, 0.0)
        cols["hip_flexion_R"] = cols["hip_flexion_R"] - 3.0
        truth = tmp_path / "truth.csv"
        write_angles_csv(truth, frames, 60.0, cols)
        out = tmp_path / "out"  # created by the operator
        scene.frame_set(9)
        assert bpy.ops.drapecap.export_report(armature=arm.name, directory=str(out), truth_csv=str(truth),
                                              take_name="walk", seconds_per_frame=1.25) == {"FINISHED"}
        assert scene.frame_current == 9
        assert sorted(p.name for p in out.iterdir()) == sorted(FILES)
        img = cv2.imread(str(out / "angles.png"))
        assert img.shape == (800, 1200, 3)
        r = json.loads((out / "report.json").read_text())
        tracked = [f for f in range(1, 13) if f != 4]
        assert r["take"] == "walk" and r["files"] == FILES and r["seconds_per_frame"] == 1.25
        assert r["frames"] == {"count": 11, "first": 1, "last": 12, "untracked": [[4, 4]], "fps": 60.0}
        assert r["confidence"]["mean"] == pytest.approx(np.mean([0.5 + 0.01 * f for f in tracked]))
        assert r["silhouette_iou"] == {"mean": pytest.approx(0.8), "min": pytest.approx(0.8)}
        acc = r["accuracy"]
        assert acc["truth"] == str(truth) and acc["lost_frames"] == [6, 7]
        knee = acc["columns"]["knee_flexion_L"]
        assert knee["max"] == pytest.approx(12.0, abs=1e-6) and knee["worst_frame"] in (6, 7)
        assert knee["mean"] == pytest.approx(24.0 / 11, abs=1e-6)
        assert acc["columns"]["hip_flexion_R"]["mean"] == pytest.approx(3.0, abs=1e-6)
        assert acc["columns"]["knee_flexion_R"]["max"] < 1e-6
        md = (out / "report.md").read_text()
        assert "# DrapeCap report: walk" in md and "untracked: 4" in md
        assert "Lost frames (knee flexion error > 10 deg): 2 of 11: 6, 7" in md

    def test_without_truth(self, scene, tmp_path):
        arm = keyed_walk(scene, n=5)
        assert bpy.ops.drapecap.export_report(armature=arm.name, directory=str(tmp_path)) == {"FINISHED"}
        r = json.loads((tmp_path / "report.json").read_text())
        assert r["accuracy"] is None and r["take"] == arm.name and r["seconds_per_frame"] is None
        assert cv2.imread(str(tmp_path / "angles.png")).shape == (800, 1200, 3)

    def test_bad_input_writes_nothing(self, scene, tmp_path):
        arm = keyed_walk(scene, n=5)
        out = tmp_path / "out"
        with pytest.raises(RuntimeError, match="does not exist"):
            bpy.ops.drapecap.export_report(armature=arm.name, directory=str(tmp_path / "no" / "out"))
        with pytest.raises(RuntimeError, match=r"missing\.csv: cannot read"):
            bpy.ops.drapecap.export_report(armature=arm.name, directory=str(out),
                                           truth_csv=str(tmp_path / "missing.csv"))
        short = tmp_path / "short.csv"
        write_angles_csv(short, np.array([1, 2]), 60.0, {c: np.zeros(2) for c in _angle_columns()})
        with pytest.raises(RuntimeError, match=r"short\.csv: no truth for tracked frame\(s\) 3, 5"):
            bpy.ops.drapecap.export_report(armature=arm.name, directory=str(out), truth_csv=str(short))
        mesh = bpy.data.objects.new("plane", bpy.data.meshes.new("plane"))
        scene.collection.objects.link(mesh)
        with pytest.raises(RuntimeError, match="'plane' is not an armature"):
            bpy.ops.drapecap.export_report(armature="plane", directory=str(out))
        bare = bpy.data.objects.new("bare", bpy.data.armatures.new("bare"))
        scene.collection.objects.link(bare)
        with pytest.raises(RuntimeError, match="'bare' has no tracked frames"):
            bpy.ops.drapecap.export_report(armature="bare", directory=str(out))
        with pytest.raises(RuntimeError, match="no output folder"):
            bpy.ops.drapecap.export_report(armature=arm.name)
        assert sorted(p.name for p in tmp_path.iterdir()) == ["short.csv"]


def _angle_columns():
    from drapecap.core.angles import ANGLE_COLUMNS

    return ANGLE_COLUMNS


class TestTrackedTake:
    def test_report_matches_evaluate_and_fbx_keeps_knees(self, tracked_take, tmp_path):
        from drapecap.cli.evaluate import evaluate_poses
        from drapecap.adapters.rig_data import load_subject, read_chain_pose

        spec, prepare_scene = tracked_take
        a, b = prepare_scene(spec)
        assert bpy.ops.drapecap.track(armature=spec["armature"], body=spec["body"], icp_iterations=2) == {"FINISHED"}
        arm = bpy.data.objects[spec["armature"]]
        result = bpy.ops.drapecap.export_report(armature=arm.name, directory=str(tmp_path),
                                                truth_csv=str(spec["truth_angles"]), take_name="tiny walk")
        assert result == {"FINISHED"}
        r = json.loads((tmp_path / "report.json").read_text())
        subject, _ = load_subject(arm)
        frames = list(range(a, b + 1))
        poses = np.array([read_chain_pose(arm, subject, frame=f) for f in frames])
        want = evaluate_poses(subject, frames, poses, spec["truth_angles"])  # the demo's figures, both legs pooled
        cols = r["accuracy"]["columns"]
        for base in ("knee_flexion", "hip_flexion", "ankle_dorsiflexion"):
            pooled = np.mean([cols[f"{base}_L"]["mean"], cols[f"{base}_R"]["mean"]])
            assert pooled == pytest.approx(want[f"{base}_mean"])
        assert len(r["accuracy"]["lost_frames"]) == want["lost_frames"]
        assert 0.0 < r["silhouette_iou"]["mean"] <= 1.0 and r["frames"]["count"] == len(frames)
        print("tracked tiny walk report:\n" + (tmp_path / "report.md").read_text())

        fbx = tmp_path / "tracked.fbx"
        assert bpy.ops.drapecap.export_fbx(armature=arm.name, filepath=str(fbx)) == {"FINISHED"}
        names = set(bpy.data.objects.keys())
        bpy.ops.import_scene.fbx(filepath=str(fbx), anim_offset=0.0)
        (imported,) = [bpy.data.objects[n] for n in set(bpy.data.objects.keys()) - names]
        sub2, _ = load_subject(imported)
        back = np.array([read_chain_pose(imported, sub2, frame=f) for f in frames])
        from drapecap.core.tracker.metrics import chain_angles_deg

        before, after = chain_angles_deg(subject, poses), chain_angles_deg(sub2, back)
        err = np.abs([after[f"knee_flexion_{s}"] - before[f"knee_flexion_{s}"] for s in "LR"])
        print(f"tracked take, FBX round trip knee flexion error: worst {err.max():.2e} deg")
        assert err.max() < 0.5
