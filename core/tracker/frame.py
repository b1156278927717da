"""One frame of the tracker: segmentation with the model's shape prior, then ICP + twist solver.

Per frame (paper §4, Fig. 11, without cloth): starting from the predicted pose, each camera's image is
segmented with the projected model as the shape prior; the model's rim points are matched to the
segmented contour and the pose is solved from all cameras' Plücker lines at once; this ICP is iterated,
then the segmentation is redone with the new pose, ``outer_iterations`` times. When the silhouettes
still disagree, neighbouring start poses are sampled (§2.4) and the best kept.
"""

from __future__ import annotations

import time
from collections import defaultdict
from contextlib import contextmanager
from typing import Sequence

import numpy as np

from ..camera import Camera
from ..correspondence import ViewTarget, mask_iou, match_rim_to_contour, silhouette_error, target_from_mask
from ..pose.correspondences import LineCorrespondences
from ..pose.sampling import best_of_samples
from ..pose.solver import TemporalPrior, TiltPrior, solve_pose
from ..cloth import Wind
from ..segmentation import broken_view, segment_mask, temporal_vote
from .model import BodyModel, PosedModel
from .pelvis_tilt import ankle_dofs, hip_dofs, tilt_dofs, tilted
from .skirt_model import ClothState
from .result import FrameResult
from .settings import TrackerSettings


class StageTimer:
    """Accumulates seconds per named stage."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = defaultdict(float)

    @contextmanager
    def __call__(self, stage: str):
        t0 = time.perf_counter()
        try:
            yield
        finally:
            self.seconds[stage] += time.perf_counter() - t0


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
    if model.skirt is None or settings.tilt_prior_weight <= 0:
        return None
    dofs = tilt_dofs(model.chain)
    if dofs is None:
        return None
    return TiltPrior(axis=dofs[0], up=np.array([0.0, 0.0, 1.0]), target=0.0, weight=settings.tilt_prior_weight)


def prior_weights(model: BodyModel, settings: TrackerSettings) -> np.ndarray:
    """(P,) temporal-prior weights in the solver's increment parametrisation."""
    w = np.full(model.chain.layout.size, settings.prior_angle_weight)
    w[:3] = settings.prior_root_rotation_weight
    w[3:6] = settings.prior_root_weight
    return w


def tracking_prior(model: BodyModel, settings: TrackerSettings, pull: np.ndarray) -> TemporalPrior | None:
    """The temporal prior towards ``pull`` ((P,) pose) with two neutral pulls towards the rest pose folded in
    (each quadratic pull combined with the temporal one: weights summed, target their weighted mean); None
    without any weight.

    - The hips' long-axis rotations, by ``settings.hip_rotation_neutral_weight``, with a skirt or ankles that can
      turn the toes: under a skirt a hidden thigh's rotation is seen only through the knee's bend, and a small
      spurious bend lets it wander to its limit; with the knee straight it is traded against the ankle's
      adduction (below), skirt or not.
    - The ankles' adduction (toes in / out), by ``settings.ankle_adduction_neutral_weight`` divided by
      ``1 + (predicted angle / ankle_adduction_neutral_scale_deg)^2`` (a clearly turned foot is pulled less): with
      the knee straight, turning the foot and turning the whole leg about its long axis draw the same outline.
    """
    weights = prior_weights(model, settings)
    pose = pull.copy()
    adduction = ankle_dofs(model.chain, 1)
    if settings.hip_rotation_neutral_weight > 0 and (model.skirt is not None or adduction):
        idx = hip_dofs(model.chain, 2)
        _pull_to_rest(pose, weights, idx, np.full(len(idx), settings.hip_rotation_neutral_weight))
    if settings.ankle_adduction_neutral_weight > 0 and adduction:
        neutral = np.full(len(adduction), settings.ankle_adduction_neutral_weight)
        if settings.ankle_adduction_neutral_scale_deg > 0:
            neutral /= 1.0 + (np.degrees(pull[adduction]) / settings.ankle_adduction_neutral_scale_deg) ** 2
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


def fit_to_targets(model: BodyModel, cameras: Sequence[Camera], targets: Sequence[ViewTarget | None],
                   x: np.ndarray, prior: TemporalPrior | None, settings: TrackerSettings,
                   timer: StageTimer, cloth: ClothState | None = None) -> tuple[PosedModel, int]:
    """ICP rounds against fixed segmentations; returns the fitted model and the solver iterations used.

    With a skirt, each round drapes it on the current pose (continuing from ``cloth``) and the pose solve
    treats the draped particles as rigidly bound to the joints they hang from (paper §4): the skirt's
    outline pulls on those joints; the next round re-drapes on the new pose.
    """
    iterations = 0
    posed = pose_model(model, x, cloth, timer)
    for _ in range(settings.icp_iterations):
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
                mi, uv, w = match_rim_to_contour(rim_idx, rim_uv, target, settings.max_points_per_view,
                                                settings.symmetric)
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
            sol = solve_pose(posed.skin, corr, posed.x, settings.solver, prior)
        iterations += sol.iterations
        step = np.abs(model.chain.local(posed.x, sol.pose)).max()
        posed = pose_model(model, sol.pose, posed.cloth if posed.skirt is not None else cloth, timer)
        if step < settings.icp_tolerance:
            break
    return posed, iterations


def skirt_row_weights(model: BodyModel, posed: PosedModel, model_idx: np.ndarray, settings: TrackerSettings
                      ) -> np.ndarray:
    """(M,) weight factor of each correspondence's model point: 1 on the body, ``pelvis_rim_weight`` on body
    vertices bound to the pelvis (the lower torso above the waistband), ``covered_body_weight`` (when set) on
    body vertices the skirt covers in the rest pose (BodyModel.covered), ``skirt_weight`` on the draped skirt,
    ``skirt_waist_weight`` (when set) on skirt particles that hang from the pelvis (the waist's free cloth, whose
    outline moves with the hidden pelvis' tilt rather than with the legs)."""
    n = model.skin.n_vertices
    out = np.ones(model_idx.size)
    body = np.flatnonzero(model_idx < n)
    out[body[model.root_bound[model_idx[body]]]] = settings.pelvis_rim_weight
    if settings.covered_body_weight is not None:
        out[body[model.covered[model_idx[body]]]] = settings.covered_body_weight
    on = model_idx >= n
    if not on.any() or posed.skirt is None:
        return out
    out[on] = settings.skirt_weight
    if settings.skirt_waist_weight is not None:
        waist = posed.skirt.joints[model_idx[on] - n] == model.skirt.root_joint
        out[np.flatnonzero(on)[waist]] = settings.skirt_waist_weight
    return out


def pose_model(model: BodyModel, x: np.ndarray, cloth: ClothState | None, timer: StageTimer) -> PosedModel:
    """``model.pose`` timed: skinning under "silhouette", draping under "drape"."""
    if model.skirt is None:
        with timer("silhouette"):
            return model.pose(x)
    t0 = time.perf_counter()
    posed = model.pose(x, cloth)
    total = time.perf_counter() - t0
    drape = posed.skirt.result.times.get("total", 0.0) if posed.skirt is not None else 0.0
    timer.seconds["drape"] += min(drape, total)
    timer.seconds["silhouette"] += max(0.0, total - drape)
    return posed


def silhouette_ious(model: BodyModel, cameras: Sequence[Camera], targets: Sequence[ViewTarget | None],
                    posed: PosedModel, timer: StageTimer) -> np.ndarray:
    """(C,) IoU of the projected model with each camera's segmentation (NaN where there is none)."""
    with timer("silhouette"):
        out = np.full(len(cameras), np.nan)
        for ci, (cam, target) in enumerate(zip(cameras, targets)):
            if target is not None:
                out[ci] = mask_iou(model.mask(posed, cam), target.mask)
    return out


def segment_all(model: BodyModel, cameras: Sequence[Camera], images: Sequence[np.ndarray | None],
                plates: Sequence[np.ndarray | None] | None, posed: PosedModel, settings: TrackerSettings,
                timer: StageTimer, previous: Sequence[np.ndarray | None] | None = None
                ) -> list[ViewTarget | None]:
    """Segment every camera's image with the posed model (legs and skirt) projected as the shape prior.

    ``previous``: the previous frame's plate differences (one per camera, or None): the segmentations are
    kept within a few pixels of them, so what appears for one frame only (an occluder, a glitch) is cut.
    """
    with timer("silhouette"):
        priors = [model.mask(posed, cam) for cam in cameras]
    masks: list[np.ndarray | None] = []
    with timer("segment"):
        for ci, image in enumerate(images):
            plate = plates[ci] if plates is not None else None
            masks.append(None if image is None else segment_mask(image, priors[ci], plate, settings.segmentation if settings.segment else None))
        if previous is not None and settings.transient_filter:
            masks = temporal_vote(masks, [previous], radius_fraction=settings.transient_radius)
        return [None if m is None else target_from_mask(m) for m in masks]


def track_frame(model: BodyModel, cameras: Sequence[Camera], images: Sequence[np.ndarray | None],
                plates: Sequence[np.ndarray | None] | None, frame: int, x_pred: np.ndarray,
                settings: TrackerSettings, timer: StageTimer | None = None,
                prior_pose: np.ndarray | None = None, cloth: ClothState | None = None,
                previous: Sequence[np.ndarray | None] | None = None) -> FrameResult:
    """Track one frame from the predicted pose ``x_pred`` ((P,) pose vector); the temporal prior pulls
    towards ``prior_pose`` (default: the prediction). ``cloth``: the skirt's state after the previous frame;
    ``previous``: the previous frame's plate differences (see :func:`segment_all`)."""
    timer = timer or StageTimer()
    with timer("segment"):  # a broken view is as good as a missing one, for the whole frame
        images = [None if im is None or broken_view(im, plates[ci] if plates is not None else None,
                                                          settings.broken_view_fraction) else im
                  for ci, im in enumerate(images)]
    # include what the timer already holds (reading, initialisation, an earlier pass over this frame)
    t0 = time.perf_counter() - sum(v for k, v in timer.seconds.items() if k != "total")
    prior = tracking_prior(model, settings, x_pred if prior_pose is None else prior_pose)
    posed = pose_model(model, x_pred, cloth, timer)
    iterations = 0
    targets: list[ViewTarget | None] = []
    ious = np.full(len(cameras), np.nan)
    outer = max(1, settings.outer_iterations)
    for k in range(outer):
        targets = segment_all(model, cameras, images, plates, posed, settings, timer, previous)
        posed, it = fit_to_targets(model, cameras, targets, posed.x, prior, settings, timer, posed.cloth)
        iterations += it
        ious = silhouette_ious(model, cameras, targets, posed, timer)
        # the wind is searched with the pose fixed, then the next alternation fits the pose with it
        if model.skirt is not None and settings.wind_search_rounds > 0 and (k < outer - 1 or outer == 1):
            posed, ious = estimate_wind(model, cameras, targets, posed, ious, settings, timer)
        tilt_here = k >= outer - settings.tilt_search_alternations  # the last alternations only
        if model.skirt is not None and settings.tilt_search_deg > 0 and tilt_here:
            posed, ious, it = search_pelvis_tilt(model, cameras, targets, posed, ious, prior, settings, timer)
            iterations += it
    error = silhouette_error(ious)
    tried = 0
    if settings.samples > 1 and error > settings.resample_error and any(t is not None for t in targets):
        posed, error, ious, it, tried = resample(model, cameras, targets, posed, prior, settings, timer)
        iterations += it
    timer.seconds["total"] = time.perf_counter() - t0
    return FrameResult(frame=frame, pose=posed.x, iou=ious, error=error, iterations=iterations,
                       timings=dict(timer.seconds), samples_tried=tried, skirt=posed.skirt)


def estimate_wind(model: BodyModel, cameras, targets, posed: PosedModel, ious: np.ndarray,
                  settings: TrackerSettings, timer: StageTimer) -> tuple[PosedModel, np.ndarray]:
    """Wind sampling (paper §3-4): with the pose fixed, try wind directions and forces around the current
    estimate (and no wind) and keep the draping with the smallest silhouette error.

    A coordinate search: each round tries the direction turned by +-``wind_turn_deg`` and the force
    changed by +-``wind_force_step_deg``; the step sizes halve when nothing improves.
    """
    best, best_ious = posed, ious
    best_err = silhouette_error(ious)
    wind = posed.skirt.wind if posed.skirt is not None else None
    heading = wind_heading(wind) if wind is not None else 0.0
    force = wind.force_deg if wind is not None else 0.0
    turn, step = settings.wind_turn_deg, settings.wind_force_step_deg
    tried: set[tuple[float, float]] = {(round(heading, 3), round(force, 3))}
    start = posed.skirt.result.draped_local if posed.skirt is not None else None
    for _ in range(settings.wind_search_rounds):
        improved = False
        candidates = [(heading + turn, force), (heading - turn, force), (heading, force + step),
                      (heading, max(0.0, force - step))]
        if force == 0.0:  # no wind yet: every direction is a neighbour
            candidates = [(h, step) for h in np.arange(0.0, 360.0, max(settings.wind_turn_deg, 1.0))]
        for h, f in candidates:
            f = min(f, settings.wind_max_force_deg)
            key = (round(h % 360.0, 3), round(f, 3))
            if key in tried:
                continue
            tried.add(key)
            trial = pose_model(model, posed.x, ClothState(wind=wind_from(h, f), start=start), timer)
            trial_ious = silhouette_ious(model, cameras, targets, trial, timer)
            err = silhouette_error(trial_ious)
            # a lifted skirt is explained by the legs under it or by wind: wind must earn its keep
            if err < best_err - settings.wind_min_gain:
                best, best_ious, best_err, improved = trial, trial_ious, err, True
        if improved:
            w = best.skirt.wind
            heading, force = (wind_heading(w), w.force_deg) if w is not None else (heading, 0.0)
        else:
            turn, step = turn / 2, step / 2
    return best, best_ious


def search_pelvis_tilt(model: BodyModel, cameras, targets, posed: PosedModel, ious: np.ndarray, prior,
                       settings: TrackerSettings, timer: StageTimer) -> tuple[PosedModel, np.ndarray, int]:
    """Pelvis tilt with both hips compensating (core.tracker.pelvis_tilt), searched with the silhouette error.

    Each round tries the tilt by +-``tilt_search_deg`` (halving when neither is better); a better one is
    refitted from and kept when the fit's error is lower still. Returns (model, ious, solver iterations).
    """
    best, best_ious = posed, ious
    best_err = silhouette_error(ious)
    step, iterations = settings.tilt_search_deg, 0
    for _ in range(settings.tilt_search_rounds):
        improved = False
        for sign in (1.0, -1.0):
            x = tilted(model.chain, best.x, sign * step)
            if x is None:
                return best, best_ious, iterations
            x = model.chain.clamp(x)
            trial = pose_model(model, x, best.cloth, timer)
            trial_ious = silhouette_ious(model, cameras, targets, trial, timer)
            trial_err = silhouette_error(trial_ious)
            if trial_err >= best_err - settings.wind_min_gain:
                continue
            best, best_ious, best_err, improved = trial, trial_ious, trial_err, True
            if settings.tilt_refit:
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


def wind_from(heading_deg: float, force_deg: float) -> Wind | None:
    """A wind blowing towards pelvis-frame heading ``heading_deg`` (0 = +Y, the subject's back; 90 = -X,
    its right) with the force angle ``force_deg``; None for no force."""
    if force_deg <= 0:
        return None
    h = np.deg2rad(heading_deg)
    return Wind(direction=np.array([-np.sin(h), np.cos(h), 0.0]), force_deg=float(force_deg))


def wind_heading(wind: Wind) -> float:
    """Inverse of :func:`wind_from`'s direction: the heading in degrees, [0, 360)."""
    d = np.asarray(wind.direction, float)
    return float(np.rad2deg(np.arctan2(-d[0], d[1])) % 360.0)


def resample(model: BodyModel, cameras, targets, posed: PosedModel, prior, settings: TrackerSettings,
             timer: StageTimer):
    """Sampling of neighbouring start poses (§2.4): keep the one with the smallest silhouette error."""
    chain = model.chain
    spreads = np.full(chain.layout.size, np.deg2rad(settings.sample_spread_deg))
    spreads[3:6] = settings.sample_spread_m
    spent = [0]
    cloth = posed.cloth

    def solve(start: np.ndarray) -> PosedModel:
        p, it = fit_to_targets(model, cameras, targets, start, prior, settings, timer, cloth)
        spent[0] += it
        return p

    def error_of(p: PosedModel) -> float:
        return silhouette_error(silhouette_ious(model, cameras, targets, p, timer))

    result = best_of_samples(chain, posed.x, solve, error_of, spreads, settings.samples, seed=settings.seed)
    ious = silhouette_ious(model, cameras, targets, result.best, timer)
    return result.best, float(result.best_error), ious, spent[0], len(result.starts)
