"""Joint-angle conventions of the lower body (the single definition used by truth files and metrics)."""

from .joints import (
    ANGLE_COLUMNS,
    BONES,
    LEG_JOINTS,
    NEUTRAL_ANKLE,
    NEUTRAL_HIP,
    PELVIS_COLUMNS,
    LegSide,
    ankle_angles,
    axis_rotation,
    body_angles,
    cardan_xzy,
    hip_angles,
    joint_rotation,
    knee_angles,
    pelvis_angles,
    pelvis_rotation,
    rest_frames,
    rotation_xzy,
)

__all__ = ["ANGLE_COLUMNS", "BONES", "LEG_JOINTS", "NEUTRAL_ANKLE", "NEUTRAL_HIP", "PELVIS_COLUMNS", "LegSide",
           "ankle_angles", "axis_rotation", "body_angles", "cardan_xzy", "hip_angles", "joint_rotation",
           "knee_angles", "pelvis_angles", "pelvis_rotation", "rest_frames", "rotation_xzy"]
