"""operators/export_fbx.py: FBX round trip keeps knee flexion, only the tracked frames, skinned meshes, bad input."""

from __future__ import annotations

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

from drapecap.operators.results import action_fcurves  # noqa: E402

from ..conftest import keyed_walk as shared_keyed_walk  # noqa: E402

FIRST = 1


def keyed_walk(scene, n: int, tracked: range | None = None, body: bool = False) -> bpy.types.Object:
    """The walk keyed on frames 1..n (with the skinned body if ``body``); confidence 0.9 on ``tracked``."""
    return shared_keyed_walk(scene, n, tracked=tracked, body=body, confidence=lambda f: 0.9)


def knee_flexion(arm, frames) -> np.ndarray:
    """(F, 2) knee flexion L, R in degrees of the armature's chain on each frame."""
    from drapecap.core.tracker.metrics import chain_angles_deg
    from drapecap.operators.rig_data import load_subject, read_chain_pose

    subject, _ = load_subject(arm)
    poses = np.array([read_chain_pose(arm, subject, frame=f) for f in frames])
    a = chain_angles_deg(subject, poses)
    return np.stack([a["knee_flexion_L"], a["knee_flexion_R"]], axis=1)


def import_fbx(path) -> list[bpy.types.Object]:
    """Import with Blender's importer, keys on the frames they were written on; returns the new objects."""
    names = set(bpy.data.objects.keys())
    assert bpy.ops.import_scene.fbx(filepath=str(path), anim_offset=0.0) == {"FINISHED"}
    return sorted((bpy.data.objects[n] for n in set(bpy.data.objects.keys()) - names), key=lambda o: o.name)


def bone_key_frames(obj) -> set[float]:
    return {k.co[0] for fc in action_fcurves(obj) if fc.data_path.startswith("pose.bones") for k in fc.keyframe_points}


class TestExportFbx:
    def test_round_trip_keeps_knee_flexion_in_a_fresh_scene(self, scene, tmp_path):
        arm = keyed_walk(scene, n=20)
        frames = list(range(FIRST, FIRST + 20))
        original = knee_flexion(arm, frames)
        path = tmp_path / "walk.fbx"
        assert bpy.ops.drapecap.export_fbx(armature=arm.name, filepath=str(path)) == {"FINISHED"}
        assert path.is_file() and not list(tmp_path.glob(".partial-*"))
        bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)  # a fresh scene
        fresh = bpy.context.scene
        fresh.render.fps, fresh.render.fps_base = 60, 1.0
        (imported,) = import_fbx(path)
        assert imported.type == "ARMATURE"
        back = knee_flexion(imported, frames)
        err = np.abs(back - original)
        print(f"FBX round trip knee flexion error: worst {err.max():.2e} deg (frame {frames[err.max(1).argmax()]}) "
              f"over {len(frames)} frames")
        assert np.ptp(original) > 30.0  # the walk really bends the knees
        assert err.max() < 0.5

    def test_only_tracked_frames_and_scene_restored(self, scene, tmp_path):
        arm = keyed_walk(scene, n=12, tracked=range(4, 10))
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
        err = np.abs(knee_flexion(imported, range(4, 10)) - knee_flexion(arm, range(4, 10)))
        assert err.max() < 0.5

    def test_skinned_meshes_optional_and_pose_mode_kept(self, scene, tmp_path):
        arm = keyed_walk(scene, n=3, body=True)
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
        arm = keyed_walk(scene, n=3)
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
