"""operators/exports.py: BVH and FBX round trips keep knee flexion, FBX bakes only the tracked frames (skinned
meshes optional), angles CSV of the tracked frames, bad input writes nothing."""

from __future__ import annotations

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

from drapecap.adapters import custom_properties as props  # noqa: E402
from drapecap.adapters.animation import action_fcurves, tracked_frames  # noqa: E402
from drapecap.adapters.rig_data import load_subject, read_chain_pose  # noqa: E402
from drapecap.core.take import read_angles_csv  # noqa: E402
from drapecap.core.tracker.metrics import chain_angles_deg  # noqa: E402

from ..conftest import keyed_walk as shared_keyed_walk  # noqa: E402

FIRST, N = 1, 40  # a 40-frame walk keyed on frames 1..40 at 60 fps


def keyed_walk(scene, n: int = N) -> bpy.types.Object:
    """The generator's armature keyed with the procedural walk, with a confidence key on every frame."""
    return shared_keyed_walk(scene, n)


def fbx_walk(scene, n: int, tracked: range | None = None, body: bool = False) -> bpy.types.Object:
    """The walk keyed on frames 1..n (with the skinned body if ``body``); confidence 0.9 on ``tracked``."""
    return shared_keyed_walk(scene, n, tracked=tracked, body=body, confidence=lambda f: 0.9)


def knee_angles(arm, frames) -> np.ndarray:
    """(F, 2) knee flexion L, R in degrees of the armature's chain on each frame."""
    subject, _ = load_subject(arm)
    poses = np.array([read_chain_pose(arm, subject, frame=f) for f in frames])
    a = chain_angles_deg(subject, poses)
    return np.stack([a["knee_flexion_L"], a["knee_flexion_R"]], axis=1)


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
        fc = next(fc for fc in action_fcurves(arm) if fc.data_path == f'["{props.CONFIDENCE}"]')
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


def import_fbx(path) -> list[bpy.types.Object]:
    """Import with Blender's importer, keys on the frames they were written on; returns the new objects."""
    names = set(bpy.data.objects.keys())
    assert bpy.ops.import_scene.fbx(filepath=str(path), anim_offset=0.0) == {"FINISHED"}
    return sorted((bpy.data.objects[n] for n in set(bpy.data.objects.keys()) - names), key=lambda o: o.name)


def bone_key_frames(obj) -> set[float]:
    return {k.co[0] for fc in action_fcurves(obj) if fc.data_path.startswith("pose.bones") for k in fc.keyframe_points}


class TestExportFbx:
    def test_round_trip_keeps_knee_flexion_in_a_fresh_scene(self, scene, tmp_path):
        arm = fbx_walk(scene, n=20)
        frames = list(range(FIRST, FIRST + 20))
        original = knee_angles(arm, frames)
        path = tmp_path / "walk.fbx"
        assert bpy.ops.drapecap.export_fbx(armature=arm.name, filepath=str(path)) == {"FINISHED"}
        assert path.is_file() and not list(tmp_path.glob(".partial-*"))
        bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)  # a fresh scene
        fresh = bpy.context.scene
        fresh.render.fps, fresh.render.fps_base = 60, 1.0
        (imported,) = import_fbx(path)
        assert imported.type == "ARMATURE"
        back = knee_angles(imported, frames)
        err = np.abs(back - original)
        print(f"FBX round trip knee flexion error: worst {err.max():.2e} deg (frame {frames[err.max(1).argmax()]}) "
              f"over {len(frames)} frames")
        assert np.ptp(original) > 30.0  # the walk really bends the knees
        assert err.max() < 0.5

    def test_only_tracked_frames_and_scene_restored(self, scene, tmp_path):
        arm = fbx_walk(scene, n=12, tracked=range(4, 10))
        other = bpy.data.objects.new("other", None)
        scene.collection.objects.link(other)
        arm.select_set(False)
        other.select_set(True)
        bpy.context.view_layer.objects.active = other
        scene.frame_set(2)
        path = tmp_path / "part"  # the extension is added
        assert bpy.ops.drapecap.export_fbx(armature=arm.name, filepath=str(path)) == {"FINISHED"}
        assert (scene.frame_start, scene.frame_end, scene.frame_current) == (1, 12, 2)
        assert bpy.context.view_layer.objects.active == other and other.select_get() and not arm.select_get()
        (imported,) = import_fbx(tmp_path / "part.fbx")  # the armature only, not the empty
        assert imported.type == "ARMATURE"
        assert min(bone_key_frames(imported)) == 4 and max(bone_key_frames(imported)) == 9
        err = np.abs(knee_angles(imported, range(4, 10)) - knee_angles(arm, range(4, 10)))
        assert err.max() < 0.5

    def test_skinned_meshes_optional_and_pose_mode_kept(self, scene, tmp_path):
        arm = fbx_walk(scene, n=3, body=True)
        bpy.context.view_layer.objects.active = arm
        bpy.ops.object.mode_set(mode="POSE")
        alone, both = tmp_path / "alone.fbx", tmp_path / "both.fbx"
        assert bpy.ops.drapecap.export_fbx(armature=arm.name, filepath=str(alone)) == {"FINISHED"}
        assert bpy.ops.drapecap.export_fbx(armature=arm.name, filepath=str(both), include_meshes=True) == {"FINISHED"}
        assert arm.mode == "POSE"
        bpy.ops.object.mode_set(mode="OBJECT")
        assert [o.type for o in import_fbx(alone)] == ["ARMATURE"]
        imported = import_fbx(both)
        assert sorted(o.type for o in imported) == ["ARMATURE", "MESH"]
        mesh = next(o for o in imported if o.type == "MESH")
        assert any(m.type == "ARMATURE" and m.object in imported for m in mesh.modifiers)
        from drapecap.sample_scenes.subject import BODY_NAME

        assert len(mesh.data.vertices) == len(bpy.data.objects[BODY_NAME].data.vertices)

    def test_bad_input_writes_nothing(self, scene, tmp_path):
        arm = fbx_walk(scene, n=3)
        with pytest.raises(RuntimeError, match="does not exist"):
            bpy.ops.drapecap.export_fbx(armature=arm.name, filepath=str(tmp_path / "no" / "x.fbx"))
        mesh = bpy.data.objects.new("plane", bpy.data.meshes.new("plane"))
        scene.collection.objects.link(mesh)
        with pytest.raises(RuntimeError, match="'plane' is not an armature"):
            bpy.ops.drapecap.export_fbx(armature="plane", filepath=str(tmp_path / "x.fbx"))
        with pytest.raises(RuntimeError, match="no object named 'nope'"):
            bpy.ops.drapecap.export_fbx(armature="nope", filepath=str(tmp_path / "x.fbx"))
        with pytest.raises(RuntimeError, match="is empty"):
            bpy.ops.drapecap.export_fbx(armature=arm.name, filepath=str(tmp_path / "x.fbx"), frame_start=3,
                                        frame_end=2)
        untracked = bpy.data.objects.new("untracked", bpy.data.armatures.new("untracked"))
        scene.collection.objects.link(untracked)
        with pytest.raises(RuntimeError, match="'untracked' has no tracked frames"):
            bpy.ops.drapecap.export_fbx(armature="untracked", filepath=str(tmp_path / "x.fbx"))
        assert list(tmp_path.iterdir()) == []
