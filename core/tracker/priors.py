"""The pose priors of the solve: a temporal pull towards the prediction, neutral pulls towards the rest pose of
what the silhouettes cannot show (a hidden thigh's or a straight leg's rotation, a foot's turn), and with a skirt
a pull of the hidden pelvis' tilt towards upright. Weights in px^2 per rad^2 (or per m^2): the solver's
residuals are reprojection distances in pixels.
"""

from __future__ import annotations

import numpy as np

from ..pose.solver import TemporalPrior, TiltPrior
from .model import BodyModel
from .pelvis_tilt import ankle_dofs, hip_dofs, tilt_dofs
from .settings import TrackerSettings


def neutral_prior(model: BodyModel, x: np.ndarray, weight: float) -> TemporalPrior | None:
    """A weak pull of the joint angles towards the rest pose (root free), for frames without history:
    what silhouettes cannot see (a straight leg's rotation about its own axis) stays anatomically neutral."""
    if weight <= 0:
        return None
    pose = x.copy()
    pose[6:] = 0.0
    w = np.zeros(model.chain.layout.size)
    w[6:] = weight
    return TemporalPrior(pose=pose, weights=w)


def upright_prior(model: BodyModel, settings: TrackerSettings) -> TiltPrior | None:
    """With a skirt, a weak pull of the pelvis tilt towards the rig's rest pose (upright): the skirt hides the
    pelvis, and tilting it with both hips turned back leaves the visible legs in place (core.tracker.pelvis_tilt)."""
    if model.skirt is None or settings.priors.tilt_weight <= 0:
        return None
    dofs = tilt_dofs(model.chain)
    if dofs is None:
        return None
    return TiltPrior(axis=dofs[0], up=np.array([0.0, 0.0, 1.0]), target=0.0, weight=settings.priors.tilt_weight)


def prior_weights(model: BodyModel, settings: TrackerSettings) -> np.ndarray:
    """(P,) temporal-prior weights in the solver's increment parametrisation."""
    w = np.full(model.chain.layout.size, settings.priors.angle_weight)
    w[:3] = settings.priors.root_rotation_weight
    w[3:6] = settings.priors.root_weight
    return w


def tracking_prior(model: BodyModel, settings: TrackerSettings, pull: np.ndarray) -> TemporalPrior | None:
    """The temporal prior towards ``pull`` ((P,) pose) with two neutral pulls towards the rest pose folded in
    (each quadratic pull combined with the temporal one: weights summed, target their weighted mean); None
    without any weight.

    - The hips' long-axis rotations, by ``settings.priors.hip_rotation_neutral_weight``, with a skirt or ankles that can
      turn the toes: under a skirt a hidden thigh's rotation is seen only through the knee's bend, and a small
      spurious bend lets it wander to its limit; with the knee straight it is traded against the ankle's
      adduction (below), skirt or not.
    - The ankles' adduction (toes in / out), by ``settings.priors.ankle_adduction_neutral_weight`` divided by
      ``1 + (predicted angle / settings.priors.ankle_adduction_neutral_scale_deg)^2`` (a clearly turned foot is
      pulled less): with the knee straight, turning the foot and turning the whole leg about its long axis draw the
      same outline.
    """
    weights = prior_weights(model, settings)
    pose = pull.copy()
    adduction = ankle_dofs(model.chain, 1)
    if settings.priors.hip_rotation_neutral_weight > 0 and (model.skirt is not None or adduction):
        idx = hip_dofs(model.chain, 2)
        _pull_to_rest(pose, weights, idx, np.full(len(idx), settings.priors.hip_rotation_neutral_weight))
    if settings.priors.ankle_adduction_neutral_weight > 0 and adduction:
        neutral = np.full(len(adduction), settings.priors.ankle_adduction_neutral_weight)
        if settings.priors.ankle_adduction_neutral_scale_deg > 0:
            neutral /= 1.0 + (np.degrees(pull[adduction]) / settings.priors.ankle_adduction_neutral_scale_deg) ** 2
        _pull_to_rest(pose, weights, adduction, neutral)
    if not np.any(weights > 0):
        return None
    return TemporalPrior(pose=pose, weights=weights, tilt=upright_prior(model, settings))


def _pull_to_rest(pose: np.ndarray, weights: np.ndarray, idx: list[int], neutral: np.ndarray) -> None:
    """Fold a pull of weight ``neutral`` (len(idx),) towards 0 (the rest pose's angle) into the quadratic pull
    ``weights (x - pose)^2`` at ``idx``, in place: ``w (x - p)^2 + n x^2 = (w + n) (x - w p / (w + n))^2 + const``."""
    total = weights[idx] + neutral
    pose[idx] = weights[idx] * pose[idx] / total
    weights[idx] = total
