"""bpy side of the subject model: armatures and skinned meshes -> core.rig data; chain poses -> keyframes.

Reading uses the evaluated depsgraph, because ``matrix_world`` and pose
matrices of the original objects are stale after a script changes them until the depsgraph is
evaluated.
"""

from __future__ import annotations

from typing import Mapping

import bpy
import numpy as np
from mathutils import Matrix

from ..core.rig.armature import ArmatureData, Bone
from ..core.rig.errors import RigError
from ..core.rig.pose_bones import pose_from_bone_matrices
from ..core.kinematics.skinning import Skin
from ..core.rig.skin import SkinnedMesh, subject_skin
from ..core.rig.subject_chain import SubjectChain, build_subject_chain

_ROTATION_PATHS = {"QUATERNION": "rotation_quaternion", "AXIS_ANGLE": "rotation_axis_angle"}


def _np(m) -> np.ndarray:
    return np.array([list(row) for row in m], dtype=np.float64)


def _evaluated(obj: bpy.types.Object) -> bpy.types.Object:
    return obj.evaluated_get(bpy.context.evaluated_depsgraph_get())


_CLAMPING_CONSTRAINTS = {"LIMIT_ROTATION", "LIMIT_LOCATION", "LIMIT_SCALE", "LIMIT_DISTANCE"}


def _check_armature(obj: bpy.types.Object) -> None:
    if obj is None or obj.type != "ARMATURE":
        t = "" if obj is None else obj.type.lower()
        kind = "nothing" if obj is None else f"{'an' if t[0] in 'aeiou' else 'a'} {t} object"
        raise RigError(f"'{getattr(obj, 'name', None)}' is not an armature (it is {kind})")
    if obj.mode == "EDIT":
        raise RigError(f"armature '{obj.name}' is in Edit Mode; leave it first (its bone data is not current)")


def check_writable(armature_obj: bpy.types.Object, bones) -> None:
    """Raise RigError if a bone to be keyed has a constraint that would override its keys (e.g. Rigify's DEF bones).

    Limit constraints are allowed (they only clamp). Call before tracking, so nothing is written.
    """
    _check_armature(armature_obj)
    for name in bones:
        pb = armature_obj.pose.bones.get(name)
        if pb is None:
            raise RigError(f"armature '{armature_obj.name}' has no pose bone '{name}'")
        for c in pb.constraints:
            if c.enabled and c.influence > 0 and c.type not in _CLAMPING_CONSTRAINTS:
                raise RigError(f"armature '{armature_obj.name}': bone '{name}' has constraint '{c.name}' ({c.type}) "
                               f"which would override its keyframes; map the roles to the bones you animate "
                               f"(e.g. Rigify's FK controls) with a bone map")


def read_armature(obj: bpy.types.Object) -> ArmatureData:
    """Rest data of an armature object: bones (world heads/tails, ``matrix_local``), parents, world matrix."""
    _check_armature(obj)
    A = _np(_evaluated(obj).matrix_world)
    bones = []
    for b in obj.data.bones:  # parents come before children
        default = (b.use_inherit_rotation and b.inherit_scale == "FULL" and b.use_local_location
                   and not b.use_relative_parent)
        head = A[:3, :3] @ np.array(b.head_local) + A[:3, 3]
        tail = A[:3, :3] @ np.array(b.tail_local) + A[:3, 3]
        bones.append(Bone(b.name, b.parent.name if b.parent else None, head, tail, _np(b.matrix_local),
                          use_deform=bool(b.use_deform), default_inherit=bool(default)))
    return ArmatureData(obj.name, bones, A)


def _armature_modifier(mesh_obj: bpy.types.Object, armature_obj: bpy.types.Object) -> bpy.types.Modifier:
    mods = [m for m in mesh_obj.modifiers if m.type == "ARMATURE" and m.object == armature_obj]
    where = f"mesh '{mesh_obj.name}'"
    if not mods:
        listed = ", ".join(f"{m.name} ({m.type})" for m in mesh_obj.modifiers) or "none"
        raise RigError(f"{where} has no Armature modifier using armature '{armature_obj.name}' (modifiers: {listed}); "
                       f"is it skinned to this armature?")
    m = mods[0]
    if len(mods) > 1:
        raise RigError(f"{where} has {len(mods)} Armature modifiers using '{armature_obj.name}'; keep one")
    if not m.show_viewport:
        raise RigError(f"{where}: Armature modifier '{m.name}' is disabled in the viewport")
    if not m.use_vertex_groups:
        raise RigError(f"{where}: Armature modifier '{m.name}' does not bind to vertex groups")
    for flag, what in (("use_bone_envelopes", "bone envelopes"), ("use_deform_preserve_volume",
                                                                  "Preserve Volume (dual quaternions)")):
        if getattr(m, flag):
            raise RigError(f"{where}: Armature modifier '{m.name}' uses {what}; DrapeCap's skin is linear blending "
                           f"of vertex groups only")
    if m.vertex_group:
        raise RigError(f"{where}: Armature modifier '{m.name}' is masked by vertex group '{m.vertex_group}'")
    return m


def read_skinned_mesh(mesh_obj: bpy.types.Object, armature_obj: bpy.types.Object,
                      max_vertices: int | None = None) -> SkinnedMesh:
    """Rest-pose world vertices, triangles and vertex-group weights of a mesh skinned to ``armature_obj``.

    The mesh is evaluated with the armature in its rest position (other modifiers and shape keys
    included), then the armature's pose position is restored. With ``max_vertices``, a denser mesh is
    simplified for the tracker by Blender's own Decimate modifier (collapse; vertex-group weights are
    interpolated), added for the evaluation only. Raises RigError naming the mesh when it is not a mesh,
    has no Armature modifier for that armature, no vertex groups, or modifiers that change its vertex count.
    """
    _check_armature(armature_obj)
    if mesh_obj is None or mesh_obj.type != "MESH":
        raise RigError(f"'{getattr(mesh_obj, 'name', None)}' is not a mesh object")
    _armature_modifier(mesh_obj, armature_obj)
    if not mesh_obj.vertex_groups:
        raise RigError(f"mesh '{mesh_obj.name}' has no vertex groups; is it skinned to armature '{armature_obj.name}'?")
    data = armature_obj.data
    saved = data.pose_position
    n_own = len(mesh_obj.data.vertices)
    decimate = None
    try:
        data.pose_position = "REST"
        if max_vertices and n_own > max_vertices:
            decimate = mesh_obj.modifiers.new("DrapeCap simplify (temporary)", "DECIMATE")
            decimate.decimate_type = "COLLAPSE"
            decimate.ratio = max_vertices / n_own
            decimate.use_collapse_triangulate = True
            mesh_obj.modifiers.move(len(mesh_obj.modifiers) - 1, 0)
        ev = _evaluated(mesh_obj)
        me = ev.to_mesh()
        try:
            n = len(me.vertices)
            if decimate is None and n != n_own:
                raise RigError(f"mesh '{mesh_obj.name}': its modifiers change the vertex count "
                               f"({n_own} -> {n}); apply them or move them after the Armature one")
            co = np.empty(n * 3, dtype=np.float64)
            me.vertices.foreach_get("co", co)
            me.calc_loop_triangles()
            tri = np.empty(len(me.loop_triangles) * 3, dtype=np.int64)
            me.loop_triangles.foreach_get("vertices", tri)
            M = _np(ev.matrix_world)
            names = tuple(g.name for g in mesh_obj.vertex_groups)
            W = np.zeros((n, len(names)))
            for i, v in enumerate(me.vertices):
                for g in v.groups:
                    if g.group < len(names):
                        W[i, g.group] = g.weight
        finally:
            ev.to_mesh_clear()
    finally:
        if decimate is not None:
            mesh_obj.modifiers.remove(decimate)
        data.pose_position = saved
        bpy.context.evaluated_depsgraph_get()
    V = co.reshape(-1, 3) @ M[:3, :3].T + M[:3, 3]
    return SkinnedMesh(mesh_obj.name, V, tri.reshape(-1, 3), names, W)


def read_rest_shape(mesh_obj: bpy.types.Object, armature_obj: bpy.types.Object) -> tuple[np.ndarray, np.ndarray]:
    """(K, 3) world vertices (metres) and (L, 3) triangles of a mesh's own shape (its modifiers, e.g. cloth
    or armature, not applied) with the armature in its rest position, e.g. the user's skirt."""
    _check_armature(armature_obj)
    if mesh_obj is None or mesh_obj.type != "MESH":
        raise RigError(f"'{getattr(mesh_obj, 'name', None)}' is not a mesh object")
    me = mesh_obj.data
    if len(me.vertices) < 3 or len(me.polygons) == 0:
        raise RigError(f"mesh '{mesh_obj.name}' has no faces")
    data = armature_obj.data
    saved = data.pose_position
    try:
        data.pose_position = "REST"
        M = _np(_evaluated(mesh_obj).matrix_world)  # parented to a bone: the rest placement
    finally:
        data.pose_position = saved
        bpy.context.evaluated_depsgraph_get()
    co = np.empty(len(me.vertices) * 3, dtype=np.float64)
    me.vertices.foreach_get("co", co)
    me.calc_loop_triangles()
    tri = np.empty(len(me.loop_triangles) * 3, dtype=np.int64)
    me.loop_triangles.foreach_get("vertices", tri)
    return co.reshape(-1, 3) @ M[:3, :3].T + M[:3, 3], tri.reshape(-1, 3)


def load_subject(armature_obj: bpy.types.Object, body_obj: bpy.types.Object | None = None,
                 bone_map: Mapping[str, str] | None = None) -> tuple[SubjectChain, Skin | None]:
    """The subject chain of an armature object (roles detected, ``bone_map`` overriding) and its body skin.

    Raises RigError (before anything is changed) for a rig without legs, a bone map naming a
    missing bone, or a body mesh not skinned to the armature.
    """
    subject = build_subject_chain(read_armature(armature_obj), bone_map=bone_map)
    skin = None if body_obj is None else subject_skin(subject, read_skinned_mesh(body_obj, armature_obj))
    return subject, skin


def read_pose_matrices(armature_obj: bpy.types.Object, bones: list[str] | None = None) -> dict[str, np.ndarray]:
    """Bone -> (4, 4) evaluated posed armature-space matrix (``PoseBone.matrix``) at the current frame."""
    _check_armature(armature_obj)
    pose = _evaluated(armature_obj).pose
    names = [b.name for b in pose.bones] if bones is None else bones
    missing = [b for b in names if b not in pose.bones]
    if missing:
        raise RigError(f"armature '{armature_obj.name}' has no pose bones {missing}")
    return {b: _np(pose.bones[b].matrix) for b in names}


def read_chain_pose(armature_obj: bpy.types.Object, subject: SubjectChain, frame: int | None = None) -> np.ndarray:
    """(P,) chain pose of the armature as posed / animated in Blender (at ``frame`` if given: the scene is set to it)."""
    if frame is not None:
        bpy.context.scene.frame_set(int(frame))
    return pose_from_bone_matrices(subject, read_pose_matrices(armature_obj, list(subject.roles.values())))


def _set_rotation(pb: bpy.types.PoseBone, quat) -> str:
    """Set the pose bone's rotation in its own mode, continuous with its current value; returns the data path."""
    mode = pb.rotation_mode
    if mode == "QUATERNION":
        if quat.dot(pb.rotation_quaternion) < 0:
            quat.negate()
        pb.rotation_quaternion = quat
    elif mode == "AXIS_ANGLE":
        axis, angle = quat.to_axis_angle()
        pb.rotation_axis_angle = (angle, axis.x, axis.y, axis.z)
    else:
        pb.rotation_euler = quat.to_matrix().to_euler(mode, pb.rotation_euler)
    return _ROTATION_PATHS.get(mode, "rotation_euler")


def write_pose_keyframes(armature_obj: bpy.types.Object, bone_locals: Mapping[str, np.ndarray], frame: int,
                         location_bones: list[str] | None = None) -> None:
    """Set pose bones to (4, 4) local matrices (``matrix_basis``) and key them at ``frame``.

    Rotation is keyed in each bone's own rotation mode (quaternion sign and Euler angles kept
    continuous with the bone's current value); location is keyed for ``location_bones``
    (default: the bones whose parent is not written, i.e. the root, e.g. the pelvis) and set
    without a key on the others; scale is set to the matrix's (1 for rigid poses) without a key.
    Keying a frame that already has keys replaces them. Raises RigError (before writing anything)
    for a missing bone or one whose constraints would override the keys (:func:`check_writable`).
    """
    check_writable(armature_obj, list(bone_locals))
    pose = armature_obj.pose
    if location_bones is None:
        location_bones = [b for b in bone_locals
                          if pose.bones[b].parent is None or pose.bones[b].parent.name not in bone_locals]
    for name, M in bone_locals.items():
        pb = pose.bones[name]
        loc, quat, scale = Matrix(np.asarray(M, dtype=np.float64).tolist()).decompose()
        pb.location = loc
        pb.scale = scale
        path = _set_rotation(pb, quat)
        pb.keyframe_insert(path, frame=frame, group=name)
        if name in location_bones:
            pb.keyframe_insert("location", frame=frame, group=name)
