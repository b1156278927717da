"""operators/track.py and adapters/tracking.py: tracking a generated take bakes keyframes; cancel, re-run and bad input."""

from __future__ import annotations

import argparse

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

from drapecap.cli.track import prepare_scene, resolve_inputs  # noqa: E402
from drapecap.core.take import read_angles_csv  # noqa: E402
from drapecap.core.tracker.metrics import angle_errors, chain_angles_deg  # noqa: E402
from drapecap.adapters.animation import action_fcurves  # noqa: E402
from drapecap.adapters.rig_data import load_subject, read_chain_pose  # noqa: E402

from ..conftest import scene_snapshot  # noqa: E402


@pytest.fixture(scope="module")
def walk_take(tmp_path_factory, registered):
    """3 frames of the procedural walk without skirt, 320x240, lens distortion on."""
    from drapecap.sample_scenes import generate_tiny_take

    return generate_tiny_take(tmp_path_factory.mktemp("track") / "walk", motion="walk", frames=3, size=(320, 240),
                              skirt=False, distortion=True, preroll=12)


def prepared(take):
    spec = resolve_inputs(argparse.Namespace(take=str(take)))
    a, b = prepare_scene(spec)
    return spec, a, b


def keys_by_curve(obj) -> dict[str, list[float]]:
    return {f"{fc.data_path}[{fc.array_index}]": [k.co[0] for k in fc.keyframe_points] for fc in action_fcurves(obj)}


class TestTrackOperator:
    def test_tracks_and_bakes_keyframes(self, walk_take):
        spec, a, b = prepared(walk_take)
        arm = bpy.data.objects[spec["armature"]]
        assert bpy.ops.drapecap.track(armature=spec["armature"], body=spec["body"]) == {"FINISHED"}
        keys = keys_by_curve(arm)
        frames = list(range(a, b + 1))
        assert any(p.startswith('pose.bones["thigh.L"].rotation') for p in keys)
        assert all(v == frames for v in keys.values()), keys
        assert keys['["drapecap_confidence"][0]'] == frames
        subject, _ = load_subject(arm)
        poses = np.array([read_chain_pose(arm, subject, frame=f) for f in frames])
        tf, truth = read_angles_csv(spec["truth_angles"])
        rows = np.searchsorted(tf, frames)
        err = angle_errors(chain_angles_deg(subject, poses), {k: v[rows] for k, v in truth.items()})
        knee = np.concatenate([err["knee_flexion_L"], err["knee_flexion_R"]])
        print("knee errors (deg) read back from the keyed armature:", np.round(knee, 2))
        assert knee.mean() < 5.0

    def test_rerun_replaces_keys(self, walk_take):
        spec, a, b = prepared(walk_take)
        arm = bpy.data.objects[spec["armature"]]
        args = dict(armature=spec["armature"], body=spec["body"], frame_start=a, frame_end=a + 1, icp_iterations=2)
        bpy.ops.drapecap.track(**args)
        first = keys_by_curve(arm)
        bpy.ops.drapecap.track(**args)
        assert keys_by_curve(arm) == first
        assert all(v == [a, a + 1] for v in first.values())

    def test_cancel_keeps_tracked_frames(self, walk_take, monkeypatch):
        import drapecap.adapters.tracking as track_module

        real = track_module.track

        def one_then_escape(*args, **kwargs):
            gen = real(*args, **kwargs)
            yield next(gen)
            raise KeyboardInterrupt  # what ESC amounts to: the loop stops between frames

        monkeypatch.setattr(track_module, "track", one_then_escape)
        spec, a, b = prepared(walk_take)
        arm = bpy.data.objects[spec["armature"]]
        result = bpy.ops.drapecap.track(armature=spec["armature"], body=spec["body"], icp_iterations=2)
        assert result == {"CANCELLED"}
        assert all(v == [a] for v in keys_by_curve(arm).values())


    def test_cancel_while_the_start_is_undecided_keeps_the_frames(self, walk_take, monkeypatch):
        """ESC while the automatic start's hypotheses are still tracked side by side (nothing yielded yet)."""
        import drapecap.adapters.tracking as track_module
        from drapecap.core.jobs import Pending

        real = track_module.track

        class EscapeAtFirstPending:
            def __init__(self, gen):
                self.gen = gen

            def __iter__(self):
                return self

            def __next__(self):
                item = next(self.gen)
                if isinstance(item, Pending) and "hypotheses" in item.note:
                    raise KeyboardInterrupt  # ESC between two frames of the undecided start
                return item

            def throw(self, exc):
                return self.gen.throw(exc)

            def close(self):
                self.gen.close()

        monkeypatch.setattr(track_module, "track", lambda *a, **k: EscapeAtFirstPending(real(*a, **k)))
        spec, a, b = prepared(walk_take)
        arm = bpy.data.objects[spec["armature"]]
        result = bpy.ops.drapecap.track(armature=spec["armature"], body=spec["body"], icp_iterations=2)
        assert result == {"CANCELLED"}
        assert all(v == [a] for v in keys_by_curve(arm).values())


def tracked_angles(take, **track_args) -> dict[str, np.ndarray]:
    """Track ``take`` with the operator and read the clinical angles back from the keyed armature."""
    spec, a, b = prepared(take)
    arm = bpy.data.objects[spec["armature"]]
    assert bpy.ops.drapecap.track(armature=spec["armature"], body=spec["body"], **track_args) == {"FINISHED"}
    subject, _ = load_subject(arm)
    return chain_angles_deg(subject, np.array([read_chain_pose(arm, subject, frame=f) for f in range(a, b + 1)]))


@pytest.fixture(scope="module")
def original_angles(walk_take):
    return tracked_angles(walk_take, icp_iterations=3)


class TestRigVariants:
    """The same take with the rig renamed (Mixamo, Rigify) or its knees rolled to bend about local Z."""

    @pytest.mark.parametrize("variant", ["mixamo", "rigify", "knee_z"])
    def test_same_angles_as_the_original_rig(self, walk_take, original_angles, variant, tmp_path):
        from drapecap.sample_scenes.rig_variants import make_variant_take

        vtake = make_variant_take(walk_take, tmp_path / variant, variant)
        spec, _, _ = prepared(vtake)
        names = bpy.data.objects[spec["armature"]].data.bones.keys()
        assert ("mixamorig:LeftLeg" in names) == (variant == "mixamo")
        assert ("DEF-shin.L" in names) == (variant == "rigify")
        angles = tracked_angles(vtake, icp_iterations=3)
        worst = max(float(np.abs(angles[k] - original_angles[k]).max()) for k in original_angles)
        print(f"{variant}: worst angle difference from the original rig {worst:.2e} deg")
        assert worst < 1e-3


class TestTrackBadInput:
    def test_footage_shorter_than_range(self, walk_take):
        spec, a, b = prepared(walk_take)
        before = scene_snapshot()
        with pytest.raises(RuntimeError, match=r"covers frames .* shorter than the frame range"):
            bpy.ops.drapecap.track(armature=spec["armature"], body=spec["body"], frame_start=a, frame_end=b + 5)
        assert scene_snapshot() == before
        assert bpy.data.objects[spec["armature"]].animation_data is None

    def test_rig_without_legs(self, walk_take):
        spec, a, b = prepared(walk_take)
        arm_data = bpy.data.armatures.new("no_legs")
        arm = bpy.data.objects.new("no_legs", arm_data)
        bpy.context.scene.collection.objects.link(arm)
        bpy.context.view_layer.objects.active = arm
        bpy.ops.object.mode_set(mode="EDIT")
        for name, z in (("hips", 1.0), ("spine", 1.2)):
            bone = arm_data.edit_bones.new(name)
            bone.head, bone.tail = (0, 0, z), (0, 0, z + 0.2)
        bpy.ops.object.mode_set(mode="OBJECT")
        before = scene_snapshot()
        with pytest.raises(RuntimeError, match="thigh"):
            bpy.ops.drapecap.track(armature="no_legs", body=spec["body"])
        assert scene_snapshot() == before

    def test_body_not_skinned(self, walk_take):
        spec, a, b = prepared(walk_take)
        mesh = bpy.data.meshes.new("loose")
        mesh.from_pydata([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [], [(0, 1, 2)])
        obj = bpy.data.objects.new("loose", mesh)
        bpy.context.scene.collection.objects.link(obj)
        before = scene_snapshot()
        with pytest.raises(RuntimeError, match="loose"):
            bpy.ops.drapecap.track(armature=spec["armature"], body="loose")
        assert scene_snapshot() == before
