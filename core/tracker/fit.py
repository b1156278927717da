"""ICP and pose (paper §2.3-2.4): the model's rim matched to every view's segmented contour, the pose solved
from all views' Plücker lines at once, repeated; the sampling of neighbouring start poses when the silhouettes
still disagree. With a skirt every pose is draped (§4) and the skirt's outline pulls on the joints it hangs from.
"""

from __future__ import annotations

import time
from typing import Sequence

import numpy as np

from ..camera import Camera
from ..cloth import DrapeParams
from ..correspondence import ViewTarget, mask_iou, match_rim_to_contour, silhouette_error
from ..correspondence import LineCorrespondences
from ..pose.sampling import best_of_samples
from ..pose.solver import TemporalPrior, solve_pose
from .model import BodyModel, PosedModel
from .settings import TrackerSettings
from .skirt_model import ClothState
from .timing import StageTimer


def pose_model(model: BodyModel, x: np.ndarray, cloth: ClothState | None, drape: DrapeParams,
               timer: StageTimer) -> PosedModel:
    """``model.pose`` (the skirt draped with ``drape``, ``TrackerSettings.cloth``) timed: skinning under
    "silhouette", draping under "drape"."""
    if model.skirt is None:
        with timer("silhouette"):
            return model.pose(x)
    t0 = time.perf_counter()
    posed = model.pose(x, cloth, drape)
    total = time.perf_counter() - t0
    drape = posed.skirt.result.times.get("total", 0.0) if posed.skirt is not None else 0.0
    timer.seconds["drape"] += min(drape, total)
    timer.seconds["silhouette"] += max(0.0, total - drape)
    return posed


def fit_to_targets(model: BodyModel, cameras: Sequence[Camera], targets: Sequence[ViewTarget | None],
                   x: np.ndarray, prior: TemporalPrior | None, settings: TrackerSettings,
                   timer: StageTimer, cloth: ClothState | None = None) -> tuple[PosedModel, int]:
    """ICP rounds against fixed segmentations; returns the fitted model and the solver iterations used.

    With a skirt, each round drapes it on the current pose (continuing from ``cloth``) and the pose solve
    treats the draped particles as rigidly bound to the joints they hang from (paper §4): the skirt's
    outline pulls on those joints; the next round re-drapes on the new pose.
    """
    iterations = 0
    posed = pose_model(model, x, cloth, settings.cloth, timer)
    for _ in range(settings.icp.iterations):
        cam_idx, model_idx, pixels, weights = [], [], [], []
        for ci, (cam, target) in enumerate(zip(cameras, targets)):
            if target is None:
                continue
            with timer("silhouette"):
                rim = model.silhouette(posed, cam).rim
                rim_idx, rim_uv = rim.vertex_ids, rim.uv
            if rim_idx.size == 0:
                continue
            with timer("correspond"):
                mi, uv, w = match_rim_to_contour(rim_idx, rim_uv, target, settings.icp.max_points_per_view,
                                                settings.icp.symmetric)
                if model.skirt is not None:  # the draped skirt is only an approximation of the cloth
                    w = w * skirt_row_weights(model, posed, mi, settings)
            cam_idx.append(np.full(mi.size, ci))
            model_idx.append(mi)
            pixels.append(uv)
            weights.append(w)
        if not cam_idx or sum(a.size for a in cam_idx) < 12:
            break
        with timer("solve"):
            corr = LineCorrespondences.from_pixels(cameras, np.concatenate(cam_idx), np.concatenate(model_idx),
                                                   np.concatenate(pixels), np.concatenate(weights))
            sol = solve_pose(posed.skin, corr, posed.x, settings.icp.solver, prior)
        iterations += sol.iterations
        step = np.abs(model.chain.local(posed.x, sol.pose)).max()
        posed = pose_model(model, sol.pose, posed.cloth if posed.skirt is not None else cloth, settings.cloth, timer)
        if step < settings.icp.tolerance:
            break
    return posed, iterations


def skirt_row_weights(model: BodyModel, posed: PosedModel, model_idx: np.ndarray, settings: TrackerSettings
                      ) -> np.ndarray:
    """(M,) weight factor of each correspondence's model point (``settings.skirt``): 1 on the body,
    ``pelvis_rim_weight`` on body vertices bound to the pelvis (the lower torso above the waistband),
    ``covered_body_weight`` (when set) on body vertices the skirt covers in the rest pose (BodyModel.covered),
    ``weight`` on the draped skirt, ``waist_weight`` (when set) on skirt particles that hang from the pelvis (the
    waist's free cloth, whose outline moves with the hidden pelvis' tilt rather than with the legs)."""
    n = model.skin.n_vertices
    out = np.ones(model_idx.size)
    body = np.flatnonzero(model_idx < n)
    out[body[model.root_bound[model_idx[body]]]] = settings.skirt.pelvis_rim_weight
    if settings.skirt.covered_body_weight is not None:
        out[body[model.covered(settings.cloth)[model_idx[body]]]] = settings.skirt.covered_body_weight
    on = model_idx >= n
    if not on.any() or posed.skirt is None:
        return out
    out[on] = settings.skirt.weight
    if settings.skirt.waist_weight is not None:
        waist = posed.skirt.joints[model_idx[on] - n] == model.skirt.root_joint
        out[np.flatnonzero(on)[waist]] = settings.skirt.waist_weight
    return out


def silhouette_ious(model: BodyModel, cameras: Sequence[Camera], targets: Sequence[ViewTarget | None],
                    posed: PosedModel, timer: StageTimer) -> np.ndarray:
    """(C,) IoU of the projected model with each camera's segmentation (NaN where there is none)."""
    with timer("silhouette"):
        out = np.full(len(cameras), np.nan)
        for ci, (cam, target) in enumerate(zip(cameras, targets)):
            if target is not None:
                out[ci] = mask_iou(model.mask(posed, cam), target.mask)
    return out


def resample(model: BodyModel, cameras, targets, posed: PosedModel, prior, settings: TrackerSettings,
             timer: StageTimer):
    """Sampling of neighbouring start poses (§2.4): keep the one with the smallest silhouette error."""
    chain = model.chain
    spreads = np.full(chain.layout.size, np.deg2rad(settings.icp.sample_spread_deg))
    spreads[3:6] = settings.icp.sample_spread_m
    spent = [0]
    cloth = posed.cloth

    def solve(start: np.ndarray) -> PosedModel:
        p, it = fit_to_targets(model, cameras, targets, start, prior, settings, timer, cloth)
        spent[0] += it
        return p

    def error_of(p: PosedModel) -> float:
        return silhouette_error(silhouette_ious(model, cameras, targets, p, timer))

    result = best_of_samples(chain, posed.x, solve, error_of, spreads, settings.icp.samples, seed=settings.seed)
    ious = silhouette_ious(model, cameras, targets, result.best, timer)
    return result.best, float(result.best_error), ious, spent[0], len(result.starts)
