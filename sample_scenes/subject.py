"""bpy: build the synthetic subject (armature, skinned lower body, skirt) in rest pose.

Bone axes follow core.angles.joints exactly: X = medio-lateral to the subject's left (the knee's
flexion axis is the thigh's and shin's local X), Y = along the bone, Z = X x Y. The builder checks
the rest matrices against core.angles.rest_frames.
"""

from __future__ import annotations

from dataclasses import dataclass

import bmesh
import bpy
import numpy as np
from mathutils import Vector

from ..adapters import custom_properties as props
from ..core.angles import rest_frames
from .anthropometry import Anthropometry, SkirtSpec
from .meshes import MeshData, body_mesh, skirt_mesh

ARMATURE_NAME = "subject_armature"
BODY_NAME = "subject_body"
SKIRT_NAME = "subject_skirt"
SKIN_RGB = (0.62, 0.45, 0.36)
SKIRT_RGB = (0.50, 0.26, 0.22)
REST_TOLERANCE = 1e-6


@dataclass
class SubjectObjects:
    armature: bpy.types.Object
    body: bpy.types.Object
    skirt: bpy.types.Object | None


def _material(name: str, rgb: tuple[float, float, float]) -> bpy.types.Material:
    mat = bpy.data.materials.new(name)
    mat.diffuse_color = (*rgb, 1.0)
    mat.roughness = 0.8
    mat.specular_intensity = 0.1
    return mat


def build_armature(body: Anthropometry, collection: bpy.types.Collection) -> bpy.types.Object:
    """The armature object (at the origin, unrotated) with the bones of core.angles.BONES."""
    data = bpy.data.armatures.new(ARMATURE_NAME)
    obj = bpy.data.objects.new(ARMATURE_NAME, data)
    collection.objects.link(obj)
    view_layer = bpy.context.view_layer
    view_layer.objects.active = obj
    bpy.ops.object.mode_set(mode="EDIT")
    frames = rest_frames()
    bones = body.bones()
    for name, (head, tail, parent) in bones.items():
        eb = data.edit_bones.new(name)
        eb.head, eb.tail = Vector(head), Vector(tail)
        eb.align_roll(Vector(frames[name][:, 2]))
    for name, (head, _tail, parent) in bones.items():
        if parent is not None:
            eb = data.edit_bones[name]
            eb.parent = data.edit_bones[parent]
            eb.use_connect = bool(np.allclose(data.edit_bones[parent].tail, head))
    bpy.ops.object.mode_set(mode="OBJECT")
    for name in bones:
        R = np.array(data.bones[name].matrix_local, dtype=np.float64)[:3, :3]
        if np.abs(R - frames[name]).max() > REST_TOLERANCE:
            raise RuntimeError(f"bone {name}: rest axes {R.round(6).tolist()} differ from core.angles.rest_frames")
    for pb in obj.pose.bones:
        pb.rotation_mode = "QUATERNION"
    return obj


def mesh_object(name: str, mesh: MeshData, collection: bpy.types.Collection, rgb: tuple[float, float, float],
                smooth: bool = True) -> bpy.types.Object:
    """A mesh object from MeshData, with consistent outward normals and one vertex group per weight set."""
    me = bpy.data.meshes.new(name)
    me.from_pydata(mesh.vertices.tolist(), [], [tuple(f) for f in mesh.faces])
    bm = bmesh.new()
    bm.from_mesh(me)
    bmesh.ops.recalc_face_normals(bm, faces=bm.faces[:])
    bm.to_mesh(me)
    bm.free()
    if smooth:
        me.shade_smooth()
    me.materials.append(_material(f"{name}_material", rgb))
    obj = bpy.data.objects.new(name, me)
    collection.objects.link(obj)
    for group, weights in mesh.groups.items():
        vg = obj.vertex_groups.new(name=group)
        for i in np.flatnonzero(weights > 1e-6):
            vg.add([int(i)], float(weights[i]), "REPLACE")
    return obj


def _skin(obj: bpy.types.Object, armature: bpy.types.Object) -> None:
    mod = obj.modifiers.new("Armature", "ARMATURE")
    mod.object = armature
    mod.use_vertex_groups = True
    mod.use_bone_envelopes = False


def build_subject(body: Anthropometry, skirt: SkirtSpec | None, collection: bpy.types.Collection) -> SubjectObjects:
    """Armature, body and (optionally) skirt in rest pose, skinned by Armature modifiers, no animation."""
    arm = build_armature(body, collection)
    body_obj = mesh_object(BODY_NAME, body_mesh(body), collection, SKIN_RGB)
    _skin(body_obj, arm)
    skirt_obj = None
    if skirt is not None:
        skirt_obj = mesh_object(SKIRT_NAME, skirt_mesh(skirt, body), collection, SKIRT_RGB)
        _skin(skirt_obj, arm)
        skirt_obj[props.SKIRT_RINGS] = skirt.rings
        skirt_obj[props.SKIRT_COLUMNS] = skirt.columns
    for o in (body_obj, skirt_obj):
        if o is not None:
            o.parent = arm
    arm[props.SUBJECT] = True
    for k, v in vars(body).items():
        arm[props.SUBJECT_MEASURE_PREFIX + k] = float(v)
    return SubjectObjects(armature=arm, body=body_obj, skirt=skirt_obj)


def bone_world_matrices(armature: bpy.types.Object) -> dict[str, np.ndarray]:
    """Bone -> (4, 4) world matrix (metres) of the evaluated pose at the current frame."""
    M = np.array(armature.matrix_world, dtype=np.float64)
    return {pb.name: M @ np.array(pb.matrix, dtype=np.float64) for pb in armature.pose.bones}
