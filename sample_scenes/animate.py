"""bpy: keyframe a Motion on the armature, set up Blender's cloth on the skirt, simulate and bake it."""

from __future__ import annotations

from typing import Callable

import bpy
import numpy as np
from scipy.spatial.transform import Rotation

from ..core.angles import BONES, rest_frames
from ..core.angles.motion import Motion
from ..adapters.animation import action_fcurves
from .subject import bone_world_matrices

# Cloth: a light cotton skirt (Blender's "Cotton" preset values, quality lowered for speed).
CLOTH = {"quality": 4, "mass": 0.15, "air_damping": 1.0, "tension_stiffness": 15.0,
         "compression_stiffness": 15.0, "shear_stiffness": 5.0, "bending_stiffness": 0.5,
         "tension_damping": 5.0, "compression_damping": 5.0, "shear_damping": 5.0}
COLLISION_DISTANCE = 0.006
BODY_THICKNESS = 0.008


def keyframe_motion(armature: bpy.types.Object, motion: Motion, first_frame: int) -> None:
    """Quaternion + pelvis location keys for frames ``first_frame .. first_frame + F - 1``.

    Keys hold the exact rest-relative rotations of Motion.local_rotations (linear interpolation;
    only integer frames are ever evaluated).
    """
    local = motion.local_rotations()
    rest_R = rest_frames()["pelvis"]
    head = np.array(armature.data.bones["pelvis"].head_local, dtype=np.float64)
    loc = (motion.pelvis_position - head) @ rest_R  # rest^T (p - head) per row
    quats = {b: Rotation.from_matrix(local[b]).as_quat(scalar_first=True) for b in BONES}
    for k in range(motion.n_frames):
        f = first_frame + k
        for b in BONES:
            pb = armature.pose.bones[b]
            pb.rotation_quaternion = quats[b][k]
            pb.keyframe_insert("rotation_quaternion", frame=f)
        pb = armature.pose.bones["pelvis"]
        pb.location = loc[k]
        pb.keyframe_insert("location", frame=f)
    for fc in action_fcurves(armature):
        for kp in fc.keyframe_points:
            kp.interpolation = "LINEAR"


def add_cloth(skirt: bpy.types.Object, body: bpy.types.Object, frame_start: int, frame_end: int) -> bpy.types.Modifier:
    """Cloth on the skirt (waistband pinned by the 'pin' group), collision on the body."""
    body.modifiers.new("Collision", "COLLISION")
    body.collision.thickness_outer = BODY_THICKNESS
    body.collision.damping = 0.5
    body.collision.cloth_friction = 5.0
    cloth = skirt.modifiers.new("Cloth", "CLOTH")
    s = cloth.settings
    for k, v in CLOTH.items():
        setattr(s, k, v)
    s.vertex_group_mass = "pin"
    cs = cloth.collision_settings
    cs.use_collision = True
    cs.distance_min = COLLISION_DISTANCE
    cs.use_self_collision = False
    cloth.point_cache.frame_start = frame_start
    cloth.point_cache.frame_end = frame_end
    return cloth


def evaluated_vertices(obj: bpy.types.Object, depsgraph: bpy.types.Depsgraph) -> np.ndarray:
    """(N, 3) world positions of the evaluated mesh's vertices (metres)."""
    ev = obj.evaluated_get(depsgraph)
    me = ev.data
    co = np.empty(len(me.vertices) * 3, dtype=np.float32)
    me.vertices.foreach_get("co", co)
    M = np.array(ev.matrix_world, dtype=np.float64)
    return (co.reshape(-1, 3).astype(np.float64) @ M[:3, :3].T + M[:3, 3]).astype(np.float32)


def simulate(scene: bpy.types.Scene, armature: bpy.types.Object, skirt: bpy.types.Object | None,
             first: int, last: int, keep_from: int,
             progress: Callable[[str], None] = print) -> tuple[dict[str, np.ndarray], np.ndarray | None]:
    """Step every frame from ``first`` to ``last`` (the cloth needs them in order).

    Returns:
        bone -> (K, 4, 4) world matrices and (K, V, 3) skirt vertices (or None) for frames keep_from..last.
    """
    mats: dict[str, list[np.ndarray]] = {b: [] for b in BONES}
    verts: list[np.ndarray] = []
    for f in range(first, last + 1):
        scene.frame_set(f)
        if (f - first) % 30 == 0 or f == last:
            progress(f"simulated frame {f} ({f - first + 1}/{last - first + 1})")
        if f < keep_from:
            continue
        for b, M in bone_world_matrices(armature).items():
            if b in mats:
                mats[b].append(M)
        if skirt is not None:
            verts.append(evaluated_vertices(skirt, bpy.context.evaluated_depsgraph_get()))
    return {b: np.array(v) for b, v in mats.items()}, (np.array(verts) if skirt is not None else None)


def bake_cloth(scene: bpy.types.Scene, skirt: bpy.types.Object) -> None:
    """Mark the stepped-through cloth cache as baked (stored in the .blend with the file)."""
    cloth = next(m for m in skirt.modifiers if m.type == "CLOTH")
    with bpy.context.temp_override(scene=scene, object=skirt, active_object=skirt, point_cache=cloth.point_cache):
        bpy.ops.ptcache.bake_from_cache()
    if not cloth.point_cache.is_baked:
        raise RuntimeError(f"skirt '{skirt.name}': cloth cache could not be baked ({cloth.point_cache.info})")
