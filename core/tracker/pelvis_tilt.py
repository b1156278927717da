"""The pelvis-tilt search: a skirt hides the pelvis, so tilting it while both hips flex the other way
leaves the visible legs where they are; only the skirt hanging from the waistband shows the difference.

The rim-to-contour fit drifts along that direction (the draped skirt is only an approximation of the cloth),
so after each frame's fit the tilt is searched with the silhouette error (as the wind is), and a better
tilt is refitted from.
"""

from __future__ import annotations

import numpy as np

from ..correspondence import silhouette_error
from ..kinematics.chain import KinematicChain
from ..kinematics.twist import exp_so3
from .fit import fit_to_targets, pose_model, silhouette_ious
from .model import BodyModel, PosedModel
from .settings import TrackerSettings
from .timing import StageTimer


def hip_dofs(chain: KinematicChain, slot: int) -> list[int]:
    """Pose-vector indices of DoF ``slot`` of each hip: the hips are the root's children with three DoFs
    (core.rig.subject_chain: 0 flexion, 1 abduction, 2 rotation about the thigh's long axis)."""
    root = chain.names[0]
    return [chain.layout.index(f"{j.name}:{slot}") for j in chain.joints if j.parent == root and len(j.axes) == 3]


def ankle_dofs(chain: KinematicChain, slot: int) -> list[int]:
    """Pose-vector indices of DoF ``slot`` of each ankle: three-DoF joints below a one-DoF grandchild of the root
    (the knee; core.rig.subject_chain: 0 flexion, 1 adduction, 2 inversion)."""
    root = chain.names[0]
    legs = {j.name for j in chain.joints if j.parent == root}
    knees = {j.name for j in chain.joints if j.parent in legs and len(j.axes) == 1}
    return [chain.layout.index(f"{j.name}:{slot}") for j in chain.joints if j.parent in knees and len(j.axes) == 3]


def tilt_dofs(chain: KinematicChain) -> tuple[np.ndarray, list[int], list[float]] | None:
    """(rest world axis (3,), the hips' flexion DoF indices, their signs along that axis) or None.

    The hips (:func:`hip_dofs`) must be two, and their first DoF (applied first in the pelvis frame) parallel
    to one axis for a tilt to be compensated exactly.
    """
    flexions = hip_dofs(chain, 0)
    if len(flexions) != 2:
        return None
    first = [p - 6 for p in flexions]
    axis = chain.dof_axes[first[0]] / np.linalg.norm(chain.dof_axes[first[0]])
    signs = [float(np.dot(chain.dof_axes[d], axis)) for d in first]
    if min(abs(s) for s in signs) < 0.999:
        return None
    return axis, flexions, [float(np.sign(s)) for s in signs]


def tilted(chain: KinematicChain, x: np.ndarray, degrees: float) -> np.ndarray | None:
    """(P,) pose ``x`` with the pelvis turned by ``degrees`` about the hips' flexion axis through the hip
    centre and both hip flexions turned back: the thighs keep their world position and direction.
    None when the chain has no such pair of hips."""
    dofs = tilt_dofs(chain)
    if dofs is None:
        return None
    axis, idx, signs = dofs
    fk = chain.forward(x)
    hips = [chain.dof_joint[i - 6] for i in idx]
    centre = fk.joint_positions[hips].mean(axis=0)
    pivot = fk.joint_positions[0]
    a = np.deg2rad(degrees)
    delta = np.zeros(chain.layout.size)
    delta[:3] = a * (fk.root[:3, :3] @ axis)
    R = exp_so3(delta[:3])
    delta[3:6] = (R - np.eye(3)) @ (pivot - centre)  # retract turns about the root joint; move it to the hips
    out = chain.retract(x, delta)
    for i, s in zip(idx, signs):
        out[i] -= s * a
    return out


def search_pelvis_tilt(model: BodyModel, cameras, targets, posed: PosedModel, ious: np.ndarray, prior,
                       settings: TrackerSettings, timer: StageTimer) -> tuple[PosedModel, np.ndarray, int]:
    """Pelvis tilt with both hips compensating (core.tracker.pelvis_tilt), searched with the silhouette error.

    Each round tries the tilt by +-``settings.tilt.search_deg`` (halving when neither is better); a better one is
    refitted from and kept when the fit's error is lower still. Returns (model, ious, solver iterations).
    """
    best, best_ious = posed, ious
    best_err = silhouette_error(ious)
    step, iterations = settings.tilt.search_deg, 0
    for _ in range(settings.tilt.rounds):
        improved = False
        for sign in (1.0, -1.0):
            x = tilted(model.chain, best.x, sign * step)
            if x is None:
                return best, best_ious, iterations
            x = model.chain.clamp(x)
            trial = pose_model(model, x, best.cloth, settings.cloth, timer)
            trial_ious = silhouette_ious(model, cameras, targets, trial, timer)
            trial_err = silhouette_error(trial_ious)
            if trial_err >= best_err - settings.tilt.min_gain:
                continue
            best, best_ious, best_err, improved = trial, trial_ious, trial_err, True
            if settings.tilt.refit:
                fitted, it = fit_to_targets(model, cameras, targets, x, prior, settings, timer, best.cloth)
                iterations += it
                fitted_ious = silhouette_ious(model, cameras, targets, fitted, timer)
                fitted_err = silhouette_error(fitted_ious)
                if fitted_err < best_err:
                    best, best_ious, best_err = fitted, fitted_ious, fitted_err
            break
        if not improved:
            step /= 2
    return best, best_ious, iterations
