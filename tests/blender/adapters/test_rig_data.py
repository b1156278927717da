"""Subject model from real Blender data: roles per naming scheme, rest matrices, keyframe round trips, skin vs Armature modifier."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

from drapecap.core.rig import (RigError, bone_locals, bone_rest_matrix, build_subject_chain,  # noqa: E402
                               find_roles, subject_skin)
from drapecap.adapters.rig_data import (load_subject, read_armature, read_chain_pose,  # noqa: E402
                                         read_pose_matrices, read_skinned_mesh, write_pose_keyframes)

# The naming schemes and leg geometry of the core tests (a conftest module cannot be imported by name).
_spec = importlib.util.spec_from_file_location(
    "rig_schemes", Path(__file__).resolve().parents[2] / "core" / "rig" / "conftest.py")
schemes = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(schemes)


def make_armature_object(name: str, bones, rolls=None, modes: dict[str, str] | None = None) -> bpy.types.Object:
    """An armature object built through edit bones from (name, parent, head, tail) tuples."""
    data = bpy.data.armatures.new(name)
    obj = bpy.data.objects.new(name, data)
    bpy.context.scene.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    bpy.ops.object.mode_set(mode="EDIT")
    for i, (n, parent, head, tail) in enumerate(bones):
        eb = data.edit_bones.new(n)
        eb.head, eb.tail = tuple(head), tuple(tail)
        eb.roll = 0.0 if rolls is None else float(rolls[i])
        if parent is not None:
            eb.parent = data.edit_bones[parent]
    bpy.ops.object.mode_set(mode="OBJECT")
    for n, mode in (modes or {}).items():
        obj.pose.bones[n].rotation_mode = mode
    return obj


def scheme_object(scheme: str, scale: float = 1.0, **kw) -> tuple[bpy.types.Object, dict[str, str]]:
    """A scheme's rig; with ``scale`` the object is scaled and its bones sized so the world rig is unchanged."""
    bones, expected = schemes.scheme_bones(scheme)
    bones = [(n, p, np.asarray(h) / scale, np.asarray(t) / scale) for n, p, h, t in bones]
    obj = make_armature_object(f"{scheme}_rig", bones, **kw)
    obj.scale = (scale, scale, scale)
    if scheme == "rigify":  # as in a generated Rigify rig, only DEF- bones deform
        for b in obj.data.bones:
            b.use_deform = b.name.startswith("DEF-")
    return obj, expected


def random_pose(sub, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    x = sub.chain.rest_pose()
    x[:3], x[3:6] = rng.normal(0, 0.4, 3), rng.normal(0, 0.2, 3)
    lo, hi = sub.chain.limits.T
    x[6:] = lo + (hi - lo) * rng.uniform(0.1, 0.9, len(lo))
    return x


def fcurves(obj: bpy.types.Object):
    """The object's F-curves (Blender 4.4+ slotted actions, or the legacy list)."""
    action = obj.animation_data.action
    if hasattr(action, "fcurves"):
        return list(action.fcurves)
    from bpy_extras import anim_utils
    return list(anim_utils.action_get_channelbag_for_slot(action, obj.animation_data.action_slot).fcurves)


def body_mesh(arm_obj: bpy.types.Object, n: int = 400, seed: int = 0, name: str = "Body") -> bpy.types.Object:
    """Random points around the legs, each weighted to the two bones nearest to it, with an Armature modifier."""
    arm = read_armature(arm_obj)
    rng = np.random.default_rng(seed)
    V = rng.uniform([-0.25, -0.25, 0.0], [0.25, 0.15, 1.4], (n, 3))
    tris = [(i, i + 1, i + 2) for i in range(0, n - 2, 3)]
    me = bpy.data.meshes.new(name)
    me.from_pydata(V.tolist(), [], tris)
    obj = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(obj)
    deform = [b for b in arm.names if arm.bone(b).use_deform]
    mids = np.array([(arm.head(b) + arm.tail(b)) / 2 for b in deform])
    groups = {b: obj.vertex_groups.new(name=b) for b in deform}
    for i, p in enumerate(V):
        near = np.argsort(np.linalg.norm(mids - p, axis=1))[:2]
        w = rng.uniform(0.2, 1.0, 2)
        for k, j in enumerate(near):
            groups[deform[j]].add([i], float(w[k]), "REPLACE")
    mod = obj.modifiers.new("Armature", "ARMATURE")
    mod.object = arm_obj
    return obj


class TestReadArmature:
    @pytest.mark.parametrize("scheme", ["blender", "mixamo", "rigify", "unreal", "cmu", "makehuman"])
    def test_roles_per_scheme(self, scene, scheme):
        obj, expected = scheme_object(scheme)
        assert find_roles(read_armature(obj)) == expected

    def test_rest_matrices_match_blender(self, scene):
        rng = np.random.default_rng(1)
        heads = rng.normal(0, 1, (20, 3))
        tails = heads + rng.normal(0, 1, (20, 3))
        tails[0] = heads[0] + [0, -0.5, 0]  # the -Y special case
        tails[1] = heads[1] + [1e-5, -0.5, 0]  # near it
        rolls = rng.uniform(-np.pi, np.pi, 20)
        obj = make_armature_object("R", [(f"b{i}", None, heads[i], tails[i]) for i in range(20)], rolls)
        for i, b in enumerate(obj.data.bones):
            np.testing.assert_allclose(np.array(b.matrix_local), bone_rest_matrix(heads[i], tails[i], rolls[i]),
                                       atol=2e-6, err_msg=b.name)

    def test_world_matrix_is_current(self, scene):
        obj, _ = scheme_object("blender")
        obj.location = (1.0, 2.0, 3.0)  # matrix_world is stale until the depsgraph is evaluated
        arm = read_armature(obj)
        np.testing.assert_allclose(arm.matrix_world[:3, 3], [1, 2, 3])
        np.testing.assert_allclose(arm.head("thigh.L"), np.array([0.1, 0, 0.92]) + [1, 2, 3], atol=1e-6)

    def test_rig_without_legs(self, scene):
        obj = make_armature_object("Torso", [("pelvis", None, (0, 0, 1), (0, 0, 1.2)),
                                             ("spine", "pelvis", (0, 0, 1.2), (0, 0, 1.5))])
        with pytest.raises(RigError, match=r"armature 'Torso': no left hip \(thigh.L\).*no right ankle \(foot.R\)"):
            find_roles(read_armature(obj))

    def test_bone_map_naming_missing_bone(self, scene):
        obj, expected = scheme_object("mixamo")
        with pytest.raises(RigError, match="role 'pelvis' names bone 'Hips', which armature 'mixamo_rig' does not have"):
            find_roles(read_armature(obj), {**expected, "pelvis": "Hips"})

    def test_not_an_armature(self, scene):
        me = bpy.data.objects.new("Empty", None)
        with pytest.raises(RigError, match=r"'Empty' is not an armature \(it is an empty object\)"):
            read_armature(me)


MODES = {"pelvis": "QUATERNION", "thigh.L": "XYZ", "shin.L": "ZXY", "foot.L": "QUATERNION",
         "thigh.R": "ZXY", "shin.R": "XYZ", "foot.R": "AXIS_ANGLE"}


class TestWritePoseKeyframes:
    @pytest.mark.parametrize("scale", [1.0, 0.01])
    def test_round_trip_at_frame_5(self, scene, scale):
        obj, _ = scheme_object("blender", scale=scale, modes=MODES)
        sub = build_subject_chain(read_armature(obj))
        x1, x5 = random_pose(sub, 1), random_pose(sub, 5)
        write_pose_keyframes(obj, bone_locals(sub, sub.chain.forward(x1)), 1)
        write_pose_keyframes(obj, bone_locals(sub, sub.chain.forward(x5)), 5)
        scene.frame_set(1)
        back1 = read_chain_pose(obj, sub)
        back5 = read_chain_pose(obj, sub, frame=5)
        np.testing.assert_allclose(back5, x5, atol=1e-5)
        np.testing.assert_allclose(back1, x1, atol=1e-5)
        paths = {fc.data_path for fc in fcurves(obj)}
        assert 'pose.bones["pelvis"].location' in paths and 'pose.bones["thigh.L"].location' not in paths
        for bone, mode in MODES.items():
            path = {"QUATERNION": "rotation_quaternion", "AXIS_ANGLE": "rotation_axis_angle"}.get(mode, "rotation_euler")
            assert f'pose.bones["{bone}"].{path}' in paths

    def test_writing_a_frame_twice_replaces_its_keys(self, scene):
        obj, _ = scheme_object("blender", modes=MODES)
        sub = build_subject_chain(read_armature(obj))
        for seed in (1, 2):
            write_pose_keyframes(obj, bone_locals(sub, sub.chain.forward(random_pose(sub, 10 * seed))), 5)
        write_pose_keyframes(obj, bone_locals(sub, sub.chain.forward(random_pose(sub, 7))), 6)
        curves = fcurves(obj)
        assert len(curves) == 3 + 4 * 3 + 3 * 4  # pelvis location, 4 Euler and 3 quaternion / axis-angle bones
        for fc in curves:
            assert [k.co[0] for k in fc.keyframe_points] == [5.0, 6.0], fc.data_path
        np.testing.assert_allclose(read_chain_pose(obj, sub, frame=5), random_pose(sub, 20), atol=1e-5)

    def test_constrained_bone_is_refused_before_writing(self, scene):
        obj, _ = scheme_object("blender")
        sub = build_subject_chain(read_armature(obj))
        obj.pose.bones["shin.L"].constraints.new("LIMIT_ROTATION")  # clamps only: fine
        c = obj.pose.bones["shin.R"].constraints.new("COPY_ROTATION")
        c.name = "Follow"
        with pytest.raises(RigError, match=r"bone 'shin.R' has constraint 'Follow' \(COPY_ROTATION\) which would "
                                           r"override its keyframes"):
            write_pose_keyframes(obj, bone_locals(sub, sub.chain.forward(random_pose(sub, 0))), 1)
        assert obj.animation_data is None  # nothing keyed

    @pytest.mark.parametrize("mode", ["XYZ", "ZXY", "QUATERNION"])
    def test_rotation_stays_continuous_through_180_degrees(self, scene, mode):
        """Keys of a pelvis turning 150..230 deg: no Euler wrap-around, no quaternion sign flip."""
        obj, _ = scheme_object("blender", modes={"pelvis": mode})
        sub = build_subject_chain(read_armature(obj))
        yaws = np.radians(np.arange(150, 231, 10))
        for f, yaw in enumerate(yaws, start=1):
            x = sub.chain.rest_pose()
            x[:3] = [0.0, 0.0, yaw]  # log_se3 wraps this at 180 deg; the keys must not
            write_pose_keyframes(obj, bone_locals(sub, sub.chain.forward(x)), f)
        path = "rotation_quaternion" if mode == "QUATERNION" else "rotation_euler"
        keys = np.array([[k.co[1] for k in fc.keyframe_points] for fc in fcurves(obj)
                         if fc.data_path == f'pose.bones["pelvis"].{path}'])
        assert keys.shape == (4 if mode == "QUATERNION" else 3, len(yaws))
        if mode == "QUATERNION":
            assert np.all(np.einsum("if,if->f", keys[:, 1:], keys[:, :-1]) > 0.99)
        else:
            # world yaw is about the pelvis bone's local Y (the bone points up)
            np.testing.assert_allclose(np.diff(keys, axis=1), [[0] * 8, [np.radians(10)] * 8, [0] * 8], atol=1e-5)
        for f, yaw in enumerate(yaws, start=1):
            back = read_chain_pose(obj, sub, frame=f)
            assert np.degrees(np.linalg.norm(back[:3])) == pytest.approx(360 - np.degrees(yaw) if yaw > np.pi
                                                                          else np.degrees(yaw), abs=1e-3)

    def test_local_axes_do_not_matter(self, scene):
        """A knee bending about its local Z (shin rolled 90 deg): 60 deg flexion reads back as 60 deg, same world pose."""
        bones, _ = schemes.scheme_bones("blender")
        worlds = []
        for name, rolls in (("RollX", None), ("RollZ", [np.pi / 2 if b[0].startswith("shin") else 0.3 for b in bones])):
            obj = make_armature_object(name, bones, rolls)
            lateral = abs(np.array(obj.data.bones["shin.L"].matrix_local)[0, 2 if rolls else 0])
            assert lateral > 0.99  # the shin's local Z (rolled) or X (not rolled) is the medio-lateral axis
            sub = build_subject_chain(read_armature(obj))
            x = sub.chain.rest_pose()
            i = sub.angle_index("shin.L", "flexion")
            x[i] = np.radians(60.0)
            write_pose_keyframes(obj, bone_locals(sub, sub.chain.forward(x)), 1)
            back = read_chain_pose(obj, sub, frame=1)
            assert back[i] == pytest.approx(np.radians(60.0), abs=1e-5)
            P = read_pose_matrices(obj)
            worlds.append({b: (P[b] @ np.linalg.inv(np.array(obj.data.bones[b].matrix_local))) for b in P})
        for b in worlds[0]:
            np.testing.assert_allclose(worlds[0][b], worlds[1][b], atol=1e-5, err_msg=b)


class TestLoadSubject:
    def test_bone_map_for_arbitrary_names(self, scene):
        bones, expected = schemes.scheme_bones("mixamo")
        new = {b[0]: f"b{i}" for i, b in enumerate(bones)}
        obj = make_armature_object("Odd", [(new[n], None if p is None else new[p], h, t) for n, p, h, t in bones])
        body = body_mesh(obj)
        sub, skin = load_subject(obj, body, {r: new[b] for r, b in expected.items()})
        assert sub.roles == {r: new[b] for r, b in expected.items()}
        assert skin.n_vertices == 400 and skin.name == "Body"

    def test_errors(self, scene):
        obj, _ = scheme_object("blender")
        other = bpy.data.objects.new("Loose", bpy.data.meshes.new("Loose"))
        bpy.context.scene.collection.objects.link(other)
        with pytest.raises(RigError, match="mesh 'Loose' has no Armature modifier"):
            load_subject(obj, other)
        with pytest.raises(RigError, match="role 'foot.R' names bone 'RightFoot'"):
            load_subject(obj, None, {"foot.R": "RightFoot"})


class TestReadSkinnedMesh:
    @pytest.mark.parametrize("scheme", ["blender", "rigify", "mixamo", "unreal"])
    def test_core_skin_matches_blenders_deformed_mesh(self, scene, scheme):
        obj, _ = scheme_object(scheme, scale=0.01 if scheme == "mixamo" else 1.0)  # Mixamo FBX: centimetres
        if scheme == "unreal":
            obj.data.bones["root"].use_deform = False  # a weighted root would stay behind (bones_outside_pelvis)
        obj.location = (0.3, -0.2, 0.1)
        obj.rotation_euler = (0.0, 0.0, 0.6)
        body = body_mesh(obj)
        body.location = (0.5, 0.0, 0.0)  # the mesh object's own transform counts too
        arm = read_armature(obj)
        sub = build_subject_chain(arm)
        mesh = read_skinned_mesh(body, obj)
        assert mesh.vertices.shape == (400, 3) and mesh.triangles.shape == (133, 3)
        skin = subject_skin(sub, mesh)
        x = random_pose(sub, 3)
        fk = sub.chain.forward(x)
        write_pose_keyframes(obj, bone_locals(sub, fk), 2)
        scene.frame_set(2)
        dg = bpy.context.evaluated_depsgraph_get()
        ev = body.evaluated_get(dg)
        me = ev.to_mesh()
        co = np.array([v.co for v in me.vertices])
        M = np.array(ev.matrix_world)
        ev.to_mesh_clear()
        blender = co @ M[:3, :3].T + M[:3, 3]
        err = np.abs(skin.pose_points(fk) - blender).max()
        assert err < 1e-5, err
        assert np.abs(blender - mesh.vertices).max() > 0.1  # the pose really moved the mesh

    def test_rest_vertices_even_when_posed(self, scene):
        obj, _ = scheme_object("blender")
        body = body_mesh(obj)
        rest = read_skinned_mesh(body, obj).vertices
        obj.pose.bones["thigh.L"].rotation_quaternion = (0.8, 0.6, 0, 0)
        np.testing.assert_allclose(read_skinned_mesh(body, obj).vertices, rest, atol=1e-6)
        assert obj.data.pose_position == "POSE"

    def test_mesh_without_armature_modifier(self, scene):
        obj, _ = scheme_object("blender")
        body = body_mesh(obj)
        body.modifiers.remove(body.modifiers[0])
        with pytest.raises(RigError, match="mesh 'Body' has no Armature modifier using armature 'blender_rig' "
                                           r"\(modifiers: none\); is it skinned to this armature\?"):
            read_skinned_mesh(body, obj)

    def test_mesh_skinned_to_another_armature(self, scene):
        obj, _ = scheme_object("blender")
        other, _ = scheme_object("mixamo")
        body = body_mesh(other)
        body.modifiers[0].object = obj  # modifier points at obj, groups name mixamo bones
        sub = build_subject_chain(read_armature(obj))
        with pytest.raises(RigError, match="mesh 'Body' has no vertex groups named after deform bones of armature "
                                           "'blender_rig'"):
            subject_skin(sub, read_skinned_mesh(body, obj))

    def test_preserve_volume_is_refused(self, scene):
        obj, _ = scheme_object("blender")
        body = body_mesh(obj)
        body.modifiers[0].use_deform_preserve_volume = True
        with pytest.raises(RigError, match="uses Preserve Volume"):
            read_skinned_mesh(body, obj)
