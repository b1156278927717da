"""The anatomical joint angles of a tracked armature on every tracked frame (the take's angles.csv columns)."""

from __future__ import annotations

import bpy
import numpy as np

from ..core.angles import ANGLE_COLUMNS, pelvis_angles, pelvis_rotation
from ..core.rig.bone_map import load_bone_map
from ..core.tracker.metrics import chain_angles_deg
from . import custom_properties as props
from .animation import tracked_frames
from .jobs import UserError
from .rig_data import load_subject, read_chain_pose


def chain_angle_table(subject, poses: np.ndarray) -> dict[str, np.ndarray]:
    """Every ANGLE_COLUMNS column -> (F,) for chain poses (F, P): the chain's angles, the pelvis from its root.

    pelvis_x/y/z are the posed head of the pelvis bone (metres), yaw/tilt/list its world rotation from
    the rest pose (the rig is assumed to face -Y at rest). Columns the chain has no DoF for (knee
    adduction / internal rotation) are NaN.
    """
    out = {c: np.full(len(poses), np.nan) for c in ANGLE_COLUMNS}
    out.update(chain_angles_deg(subject, poses))
    head = subject.armature.head(subject.roles["pelvis"])
    rest = np.eye(4)
    rest[:3, :3] = pelvis_rotation(0.0, 0.0, 0.0)
    rest[:3, 3] = head
    pelvis = np.array([subject.bone_transforms(subject.chain.forward(p))["pelvis"] @ rest for p in poses])
    out.update(pelvis_angles(pelvis.reshape(-1, 4, 4)))
    return out


def tracked_angle_table(context, arm: bpy.types.Object, bone_map_path: str = "") -> tuple[list[int], dict]:
    """The tracked frames and every angles-CSV column -> (F,) on them (the scene's frame is restored).

    Raises UserError when the armature has no tracked frames, RigError for a rig without legs.
    """
    frames = tracked_frames(arm)
    if not frames:
        raise UserError(f"armature '{arm.name}' has no tracked frames (no '{props.CONFIDENCE}' keys); track it first")
    bone_map = load_bone_map(bpy.path.abspath(bone_map_path)) if bone_map_path else None
    subject, _ = load_subject(arm, bone_map=bone_map)
    scene = context.scene
    current = scene.frame_current
    try:
        poses = np.array([read_chain_pose(arm, subject, frame=f) for f in frames])
    finally:
        scene.frame_set(current)
    return frames, chain_angle_table(subject, poses)
