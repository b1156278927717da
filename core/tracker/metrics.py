"""Accuracy of a tracked take against ground truth, in the clinical conventions of core/angles."""

from __future__ import annotations

from typing import Mapping

import numpy as np

# angles.csv column -> (chain role, chain DoF); the chain's angles are anatomical by construction
# (core/rig/subject_chain.py), so they compare with the truth's clinical angles on any rig.
CHAIN_ANGLES: dict[str, tuple[str, str]] = {}
for _side in ("L", "R"):
    CHAIN_ANGLES.update({
        f"knee_flexion_{_side}": (f"shin.{_side}", "flexion"),
        f"hip_flexion_{_side}": (f"thigh.{_side}", "flexion"),
        f"hip_abduction_{_side}": (f"thigh.{_side}", "abduction"),
        f"hip_internal_rotation_{_side}": (f"thigh.{_side}", "rotation"),
        f"ankle_dorsiflexion_{_side}": (f"foot.{_side}", "flexion"),
        f"ankle_inversion_{_side}": (f"foot.{_side}", "inversion"),
        f"ankle_adduction_{_side}": (f"foot.{_side}", "adduction"),
    })
LOST_KNEE_ERROR_DEG = 10.0


def chain_angles_deg(subject, poses: np.ndarray) -> dict[str, np.ndarray]:
    """Column -> (F,) degrees of the tracked poses (F, P); knee flexion includes the rig's rest bend."""
    poses = np.atleast_2d(poses)
    out = {}
    for column, (role, dof) in CHAIN_ANGLES.items():
        values = poses[:, subject.angle_index(role, dof)].copy()
        if role.startswith("shin."):
            values = values + subject.knee_rest_bend[role[-1]]
        out[column] = np.rad2deg(values)
    return out


def angle_errors(tracked: Mapping[str, np.ndarray], truth: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Column -> (F,) absolute error, degrees, for the columns both have."""
    return {c: np.abs(np.asarray(tracked[c]) - np.asarray(truth[c])) for c in tracked if c in truth}


def summary(errors: Mapping[str, np.ndarray]) -> dict[str, float]:
    """Mean and 95th percentile per joint angle (both legs pooled) and the lost-frame count."""
    out: dict[str, float] = {}
    for base in sorted({c[:-2] for c in errors}):
        both = np.concatenate([errors[f"{base}_{s}"] for s in ("L", "R") if f"{base}_{s}" in errors])
        out[f"{base}_mean"] = float(both.mean())
        out[f"{base}_p95"] = float(np.percentile(both, 95))
    knee = np.maximum(errors.get("knee_flexion_L", 0.0), errors.get("knee_flexion_R", 0.0))
    out["lost_frames"] = float(np.count_nonzero(np.asarray(knee) > LOST_KNEE_ERROR_DEG))
    return out
