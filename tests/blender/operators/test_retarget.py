"""drapecap.retarget in Blender: a keyed Blender-named source onto Mixamo- and Rigify-named targets with other rest poses.

Source: straight legs, roll 0 (knee about local X), keyed with 20 frames of hip flexion / abduction / rotation,
knee flexion 0..90 and a walking, turning pelvis. Targets (tests/core/rig/test_retarget.py): Mixamo names in an
A-pose (legs spread 3 deg), longer legs, other rolls; Rigify DEF- bones with twist bones under a root, the knee
bent 5.7 deg at rest (thigh tilted 2.9 deg forward), shorter legs, other rolls, Euler rotation modes.

What is compared (read back from the keyed targets with read_chain_pose / chain_angles_deg):
- thigh, shin and foot world directions: equal to the source's (the same visual pose on the avatar);
- the anatomical knee angle (rest bend included): equal to the source's;
- hip flexion: equal to the source's up to the constant rest offset, i.e. the target's own angle when the
  source stands at rest (0 for the Mixamo rig, -2.9 deg for the Rigify rig whose rest thigh leans forward:
  a thigh pointing where the source's does is 2.9 deg less flexed from that rest). Raw values are printed.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

from drapecap.core.kinematics.twist import exp_so3  # noqa: E402
from drapecap.core.rig.pose_bones import bone_locals  # noqa: E402
from drapecap.core.rig.retarget import plan_retarget  # noqa: E402
from drapecap.core.rig.subject_chain import build_subject_chain  # noqa: E402
from drapecap.core.tracker.metrics import chain_angles_deg  # noqa: E402
from drapecap.adapters.animation import action_fcurves  # noqa: E402
from drapecap.adapters.retarget import rest_offsets_deg  # noqa: E402
from drapecap.adapters.rig_data import read_armature, read_chain_pose, write_pose_keyframes  # noqa: E402
from drapecap.adapters import custom_properties as props  # noqa: E402

_spec = importlib.util.spec_from_file_location(
    "retarget_rigs", Path(__file__).resolve().parents[2] / "core" / "rig" / "test_retarget.py")
rigs = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(rigs)

FIRST, N = 1, 20
SIDES = ("L", "R")


def build(kind: str, name: str | None = None, modes: dict[str, str] | None = None,
          rename: dict[str, str] | None = None) -> bpy.types.Object:
    """An armature object of one of the test rigs, built through edit bones (rolls included)."""
    rename = rename or {}
    data = bpy.data.armatures.new(name or kind)
    obj = bpy.data.objects.new(name or kind, data)
    bpy.context.scene.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    bpy.ops.object.mode_set(mode="EDIT")
    for n, parent, head, tail, roll in rigs.rig_bones(kind):
        eb = data.edit_bones.new(rename.get(n, n))
        eb.head, eb.tail, eb.roll = tuple(head), tuple(tail), float(roll)
        if parent is not None:
            eb.parent = data.edit_bones[rename.get(parent, parent)]
    bpy.ops.object.mode_set(mode="OBJECT")
    for n, mode in (modes or {}).items():
        obj.pose.bones[n].rotation_mode = mode
    return obj


def keyed_source(scene) -> bpy.types.Object:
    """The source keyed like a tracked armature (its writer, confidence keys) on frames FIRST..FIRST+N-1."""
    scene.frame_start, scene.frame_end = FIRST, FIRST + N - 1
    obj = build("source")
    sub = build_subject_chain(read_armature(obj))
    for i, x in enumerate(rigs.source_motion(sub, N)):
        write_pose_keyframes(obj, bone_locals(sub, sub.chain.forward(x)), FIRST + i)
        obj[props.CONFIDENCE] = 1.0
        obj.keyframe_insert(f'["{props.CONFIDENCE}"]', frame=FIRST + i)
    return obj


RIGIFY_MODES = {"DEF-thigh.L": "XYZ", "DEF-shin.L": "YZX", "DEF-foot.R": "ZXY", "DEF-shin.R": "AXIS_ANGLE"}


def targets() -> dict[str, bpy.types.Object]:
    return {"mixamo": build("mixamo"), "rigify": build("rigify", modes=RIGIFY_MODES)}


def retarget(source: bpy.types.Object, target: bpy.types.Object, **kw) -> set[str]:
    return bpy.ops.drapecap.retarget(source=source.name, target=target.name, **kw)


def read_angles(obj: bpy.types.Object, frames) -> tuple[dict[str, np.ndarray], object]:
    sub = build_subject_chain(read_armature(obj))
    return chain_angles_deg(sub, np.array([read_chain_pose(obj, sub, frame=f) for f in frames])), sub


def world_directions(obj: bpy.types.Object, sub, frames) -> np.ndarray:
    """(F, 2 sides, 3 segments, 3) unit world directions hip->knee, knee->ankle, ankle->toe tip (toe or foot tail)."""
    out = []
    for f in frames:
        bpy.context.scene.frame_set(f)
        ev = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
        A = np.array(ev.matrix_world)
        def pos(b: str, tail: bool = False) -> np.ndarray:
            pb = ev.pose.bones[b]
            return (A @ np.append(np.array(pb.tail if tail else pb.head), 1.0))[:3]

        per = []
        for s in SIDES:
            hip, knee, ankle = (pos(sub.roles[f"{r}.{s}"]) for r in ("thigh", "shin", "foot"))
            children = obj.data.bones[sub.roles[f"foot.{s}"]].children
            foot = pos(children[0].name if children else sub.roles[f"foot.{s}"], tail=True)
            d = np.array([knee - hip, ankle - knee, foot - ankle])
            per.append(d / np.linalg.norm(d, axis=1, keepdims=True))
        out.append(per)
    return np.array(out)


def angle_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.degrees(np.arccos(np.clip(np.sum(a * b, axis=-1), -1.0, 1.0)))


@pytest.fixture
def retargeted(scene):
    src = keyed_source(scene)
    tgts = targets()
    for t in tgts.values():
        assert retarget(src, t) == {"FINISHED"}
    return src, tgts


FRAMES = list(range(FIRST, FIRST + N))


class TestRetarget:
    def test_angles_preserved(self, retargeted, capsys):
        src, tgts = retargeted
        a_src, src_sub = read_angles(src, FRAMES)
        knee = a_src["knee_flexion_L"]
        assert knee.min() < 1.0 and knee.max() > 89.0  # the motion does span 0..90
        for kind, obj in tgts.items():
            a_tgt, sub = read_angles(obj, FRAMES)
            plan = plan_retarget(read_armature(src), src_sub.roles, read_armature(obj), sub.roles)
            offsets = rest_offsets_deg(plan)
            worst = {}
            for s in SIDES:
                k, h = f"knee_flexion_{s}", f"hip_flexion_{s}"
                worst[k] = np.abs(a_tgt[k] - a_src[k]).max()
                worst[h + " raw"] = np.abs(a_tgt[h] - a_src[h]).max()
                worst[h + " - rest offset"] = np.abs(a_tgt[h] - offsets[h] - a_src[h]).max()
            with capsys.disabled():
                print(f"\n{kind}: rest offsets {({c: round(v, 2) for c, v in offsets.items() if abs(v) > 1e-3})}; "
                      f"worst errors (deg): " + ", ".join(f"{c} {v:.2e}" for c, v in worst.items()))
            for s in SIDES:
                assert worst[f"knee_flexion_{s}"] < 1.0
                assert worst[f"hip_flexion_{s} - rest offset"] < 2.0
            if kind == "mixamo":  # the A-pose spread does not touch flexion
                assert max(worst[f"hip_flexion_{s} raw"] for s in SIDES) < 2.0
                assert offsets["hip_abduction_L"] == pytest.approx(-rigs.SPREAD_DEG, abs=1e-3)
            else:
                assert offsets["hip_flexion_L"] == pytest.approx(-np.degrees(np.arctan2(0.02, 0.4)), abs=1e-3)

    def test_same_world_directions(self, retargeted, capsys):
        src, tgts = retargeted
        src_dirs = world_directions(src, build_subject_chain(read_armature(src)), FRAMES)
        for kind, obj in tgts.items():
            err = angle_deg(world_directions(obj, build_subject_chain(read_armature(obj)), FRAMES), src_dirs)
            with capsys.disabled():
                print(f"\n{kind}: worst world-direction errors (deg): thigh {err[:, :, 0].max():.2e}, "
                      f"shin {err[:, :, 1].max():.2e}, foot {err[:, :, 2].max():.2e}")
            assert err[:, :, :2].max() < 1.0
            assert err[:, :, 2].max() < 1.0

    def test_keys_in_each_bones_mode_and_pelvis_location(self, retargeted):
        _, tgts = retargeted
        paths = {(fc.data_path, fc.array_index): len(fc.keyframe_points) for fc in action_fcurves(tgts["rigify"])}
        assert ('pose.bones["DEF-thigh.L"].rotation_euler', 0) in paths
        assert ('pose.bones["DEF-shin.R"].rotation_axis_angle', 3) in paths
        assert ('pose.bones["DEF-thigh.R"].rotation_quaternion', 3) in paths
        assert ('pose.bones["DEF-spine"].location', 2) in paths
        assert ('pose.bones["DEF-shin.L"].location', 0) not in paths  # heads follow their parents
        assert ('pose.bones["DEF-toe.L"].rotation_quaternion', 0) not in paths  # not on the chain
        assert set(paths.values()) == {N}

    def test_pelvis_displacement_scaled(self, retargeted):
        src, tgts = retargeted
        tgt = tgts["mixamo"]
        scene = bpy.context.scene
        heads = []
        for obj, bone in ((src, "pelvis"), (tgt, "mixamorig:Hips")):
            per = []
            for f in (FIRST, FIRST + N - 1):
                scene.frame_set(f)
                per.append(np.array(obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).pose.bones[bone].head))
            heads.append(per[1] - per[0])
        assert np.linalg.norm(heads[0]) > 0.5
        np.testing.assert_allclose(heads[1], heads[0] * 0.97 / 0.84, atol=1e-5)

    def test_rerun_replaces_keys(self, retargeted):
        src, tgts = retargeted
        tgt = tgts["rigify"]
        before = {(fc.data_path, fc.array_index): np.array([tuple(k.co) for k in fc.keyframe_points])
                  for fc in action_fcurves(tgt)}
        assert retarget(src, tgt) == {"FINISHED"}
        after = {(fc.data_path, fc.array_index): np.array([tuple(k.co) for k in fc.keyframe_points])
                 for fc in action_fcurves(tgt)}
        assert after.keys() == before.keys()
        for key in before:
            assert after[key].shape == (N, 2), key
            np.testing.assert_allclose(after[key], before[key], atol=1e-5, err_msg=str(key))


class TestOptions:
    def test_without_rest_matching_the_rest_bend_adds_up(self, scene):
        """match_rest off: the Rigify knee keeps its 5.7 deg rest bend on top of the source's knee angle."""
        src = keyed_source(scene)
        tgt = build("rigify")
        assert retarget(src, tgt, match_rest=False) == {"FINISHED"}
        a_src, src_sub = read_angles(src, FRAMES)
        a_tgt, sub = read_angles(tgt, FRAMES)
        for s in SIDES:
            extra = np.degrees(sub.knee_rest_bend[s] - src_sub.knee_rest_bend[s])
            assert extra == pytest.approx(2 * np.degrees(np.arctan2(0.02, 0.4)), abs=1e-3)
            np.testing.assert_allclose(a_tgt[f"knee_flexion_{s}"], a_src[f"knee_flexion_{s}"] + extra, atol=1e-3)

    def test_fbx_style_object_transform(self, scene):
        """A target inside an object scaled 0.01 and turned (Y-up bones, as FBX imports are): the same pose."""
        src = keyed_source(scene)
        plain = build("mixamo")
        A = np.eye(4)
        A[:3, :3] = 0.01 * exp_so3([np.pi / 2, 0.0, 0.0])
        A[:3, 3] = [1.5, 0.2, 0.0]
        Ai = np.linalg.inv(A)
        local = lambda p: Ai[:3, :3] @ p + Ai[:3, 3]
        data = bpy.data.armatures.new("fbx")
        fbx = bpy.data.objects.new("fbx", data)
        scene.collection.objects.link(fbx)
        fbx.location, fbx.rotation_euler, fbx.scale = (1.5, 0.2, 0.0), (np.pi / 2, 0.0, 0.0), (0.01,) * 3
        bpy.context.view_layer.objects.active = fbx
        bpy.ops.object.mode_set(mode="EDIT")
        for n, parent, head, tail, roll in rigs.rig_bones("mixamo"):
            eb = data.edit_bones.new(n)
            eb.head, eb.tail, eb.roll = tuple(local(head)), tuple(local(tail)), float(roll)
            if parent is not None:
                eb.parent = data.edit_bones[parent]
        bpy.ops.object.mode_set(mode="OBJECT")
        for t in (plain, fbx):
            assert retarget(src, t) == {"FINISHED"}
        a_plain, _ = read_angles(plain, FRAMES)
        a_fbx, sub = read_angles(fbx, FRAMES)
        for c in ("knee_flexion_L", "knee_flexion_R", "hip_flexion_L", "hip_abduction_R", "hip_internal_rotation_L"):
            np.testing.assert_allclose(a_fbx[c], a_plain[c], atol=1e-3, err_msg=c)
        d_src = world_directions(src, build_subject_chain(read_armature(src)), FRAMES)
        assert angle_deg(world_directions(fbx, sub, FRAMES), d_src)[:, :, :2].max() < 1e-2


class TestSampleSubject:
    def test_generators_armature_onto_both_targets(self, scene, capsys):
        """DrapeCap's own subject (what the tracker keys) keyed with the generator's dance: knee, directions kept."""
        from drapecap.sample_scenes.animate import keyframe_motion
        from drapecap.sample_scenes.anthropometry import Anthropometry
        from drapecap.sample_scenes.motions import dance
        from drapecap.sample_scenes.subject import build_armature

        body = Anthropometry()
        src = build_armature(body, scene.collection)
        keyframe_motion(src, dance(N, body), FIRST)
        src_sub = build_subject_chain(read_armature(src))
        a_src = chain_angles_deg(src_sub, np.array([read_chain_pose(src, src_sub, frame=f) for f in FRAMES]))
        d_src = world_directions(src, src_sub, FRAMES)
        for kind, obj in targets().items():
            assert retarget(src, obj) == {"FINISHED"}
            a_tgt, sub = read_angles(obj, FRAMES)
            knee = max(np.abs(a_tgt[f"knee_flexion_{s}"] - a_src[f"knee_flexion_{s}"]).max() for s in SIDES)
            dirs = angle_deg(world_directions(obj, sub, FRAMES), d_src)[:, :, :2].max()
            with capsys.disabled():
                print(f"\nsample subject -> {kind}: worst knee flexion error {knee:.2e} deg, "
                      f"thigh/shin direction {dirs:.2e} deg")
            assert knee < 1.0 and dirs < 1.0


class TestRealMocap:
    @pytest.mark.parametrize("take, scale", [("cmu_131_01", 0.056444), ("xia_neutral_01_000", 0.01)])
    def test_bvh_onto_both_targets(self, scene, shared_data, capsys, take, scale):
        """Real motion capture imported with Blender's BVH importer (CMU: legs spread ~20 deg at rest, 3-DoF knees)."""
        import addon_utils

        addon_utils.enable("io_anim_bvh", default_set=False)
        bpy.ops.import_anim.bvh(filepath=str(shared_data / "mocap" / f"{take}.bvh"), global_scale=scale,
                                use_fps_scale=False, axis_forward="-Z", axis_up="Y")
        src = next(o for o in scene.objects if o.type == "ARMATURE")
        frames = list(range(1, 121, 2))
        a_src, src_sub = read_angles(src, frames)
        d_src = world_directions(src, src_sub, frames)
        for kind, obj in targets().items():
            assert retarget(src, obj, frame_start=1, frame_end=120) == {"FINISHED"}
            a_tgt, sub = read_angles(obj, frames)
            Q = plan_retarget(read_armature(src), src_sub.roles, read_armature(obj), sub.roles).heading
            knee = max(np.abs(a_tgt[f"knee_flexion_{s}"] - a_src[f"knee_flexion_{s}"]).max() for s in SIDES)
            d_tgt = world_directions(obj, sub, frames)[:, :, :2]
            raw = angle_deg(d_tgt, d_src[:, :, :2]).max()
            turned = angle_deg(d_tgt, d_src[:, :, :2] @ Q.T).max()  # the source's facing turned to the target's
            with capsys.disabled():
                span = f"{a_src['knee_flexion_L'].min():.0f}..{a_src['knee_flexion_L'].max():.0f}"
                print(f"\n{take} -> {kind}: knee flexion {span} deg, worst error {knee:.2e} deg; "
                      f"thigh/shin directions {raw:.3f} deg in world, {turned:.2e} deg"
                      f" with the heading alignment ({np.degrees(np.arccos(np.clip(Q[0, 0], -1, 1))):.2f} deg)")
            assert knee < 1.0 and raw < 1.0 and turned < 0.01


class TestFrames:
    def test_range_keys_every_frame(self, scene):
        src = keyed_source(scene)
        tgt = build("mixamo")
        assert retarget(src, tgt, frame_start=3, frame_end=6) == {"FINISHED"}
        frames = {int(k.co[0]) for fc in action_fcurves(tgt) for k in fc.keyframe_points}
        assert frames == {3, 4, 5, 6}

    def test_keyed_frames_without_confidence(self, scene):
        src = build("source")
        sub = build_subject_chain(read_armature(src))
        x = rigs.source_motion(sub, 3)
        for f, xi in zip((2, 5, 9), x):
            write_pose_keyframes(src, bone_locals(sub, sub.chain.forward(xi)), f)
        tgt = build("mixamo")
        assert retarget(src, tgt) == {"FINISHED"}
        assert {int(k.co[0]) for fc in action_fcurves(tgt) for k in fc.keyframe_points} == {2, 5, 9}

    def test_restores_current_frame(self, scene):
        src = keyed_source(scene)
        scene.frame_set(7)
        assert retarget(src, build("mixamo")) == {"FINISHED"}
        assert scene.frame_current == 7


def _untouched(obj: bpy.types.Object) -> tuple:
    return (obj.animation_data is None or obj.animation_data.action is None,
            [tuple(pb.matrix_basis.col[3]) + tuple(pb.rotation_quaternion) for pb in obj.pose.bones])


class TestErrors:
    def test_target_without_legs(self, scene):
        src = keyed_source(scene)
        data = bpy.data.armatures.new("Stick")
        tgt = bpy.data.objects.new("Stick", data)
        scene.collection.objects.link(tgt)
        bpy.context.view_layer.objects.active = tgt
        bpy.ops.object.mode_set(mode="EDIT")
        root = data.edit_bones.new("Hips")
        root.head, root.tail = (0, 0, 1), (0, 0, 1.2)
        spine = data.edit_bones.new("Spine")
        spine.head, spine.tail, spine.parent = (0, 0, 1.2), (0, 0, 1.5), root
        bpy.ops.object.mode_set(mode="OBJECT")
        actions, frame, before = len(bpy.data.actions), scene.frame_current, _untouched(tgt)
        with pytest.raises(RuntimeError, match=r"armature 'Stick': no left hip \(thigh.L\).*no right hip \(thigh.R\)"):
            retarget(src, tgt)
        assert _untouched(tgt) == before and before[0]
        assert len(bpy.data.actions) == actions and scene.frame_current == frame

    def test_bone_map(self, scene, tmp_path):
        src = keyed_source(scene)
        names = {n: f"b{i}" for i, (n, *_rest) in enumerate(rigs.rig_bones("mixamo"))}
        tgt = build("mixamo", name="Custom", rename=names)
        with pytest.raises(RuntimeError, match="armature 'Custom': no left hip"):
            retarget(src, tgt)
        path = tmp_path / "map.json"
        roles = {"pelvis": "Hips", "thigh": "UpLeg", "shin": "Leg", "foot": "Foot"}
        bone_map = {"pelvis": names["mixamorig:Hips"]}
        for s, side in (("L", "Left"), ("R", "Right")):
            for r in ("thigh", "shin", "foot"):
                bone_map[f"{r}.{s}"] = names[f"mixamorig:{side}{roles[r]}"]
        path.write_text(json.dumps(bone_map))
        assert retarget(src, tgt, bone_map=str(path)) == {"FINISHED"}
        a_src, _ = read_angles(src, FRAMES[::5])
        sub = build_subject_chain(read_armature(tgt), bone_map)
        a_tgt = chain_angles_deg(sub, np.array([read_chain_pose(tgt, sub, frame=f) for f in FRAMES[::5]]))
        np.testing.assert_allclose(a_tgt["knee_flexion_R"], a_src["knee_flexion_R"], atol=1e-3)

    def test_bad_bone_map_file(self, scene, tmp_path):
        src = keyed_source(scene)
        tgt = build("mixamo")
        path = tmp_path / "map.json"
        path.write_text('{"thigh.L": 3}')
        with pytest.raises(RuntimeError, match=r"map.json: thigh.L: bone name must be a non-empty string"):
            retarget(src, tgt, bone_map=str(path))
        assert _untouched(tgt)[0]

    def test_constrained_target_bone(self, scene):
        src = keyed_source(scene)
        tgt = build("rigify")
        c = tgt.pose.bones["DEF-shin.L"].constraints.new("COPY_TRANSFORMS")
        c.target = tgt
        with pytest.raises(RuntimeError, match=r"bone 'DEF-shin.L' has constraint"):
            retarget(src, tgt)
        assert _untouched(tgt)[0]

    def test_same_armature(self, scene):
        src = keyed_source(scene)
        with pytest.raises(RuntimeError, match="source and target are the same armature 'source'"):
            retarget(src, src)

    def test_not_an_armature(self, scene):
        src = keyed_source(scene)
        mesh = bpy.data.objects.new("Mesh", bpy.data.meshes.new("Mesh"))
        scene.collection.objects.link(mesh)
        with pytest.raises(RuntimeError, match="target 'Mesh' is not an armature"):
            bpy.ops.drapecap.retarget(source=src.name, target="Mesh")
