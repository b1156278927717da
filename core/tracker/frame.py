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
from ..correspondence import mask_iou
from ..pose.correspondences import LineCorrespondences
from ..pose.sampling import best_of_samples
from ..pose.solver import TemporalPrior, solve_pose
from . import views
from .model import BodyModel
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


def prior_weights(model: BodyModel, settings: TrackerSettings) -> np.ndarray:
    """(P,) temporal-prior weights in the solver's increment parametrisation."""
    w = np.full(model.chain.layout.size, settings.prior_angle_weight)
    w[:3] = settings.prior_root_rotation_weight
    w[3:6] = settings.prior_root_weight
    return w


def fit_to_targets(model: BodyModel, cameras: Sequence[Camera], targets: Sequence[views.ViewTarget | None],
                   x: np.ndarray, prior: TemporalPrior | None, settings: TrackerSettings,
                   timer: StageTimer) -> tuple[np.ndarray, int]:
    """ICP rounds against fixed segmentations; returns the pose and the solver iterations used."""
    iterations = 0
    for _ in range(settings.icp_iterations):
        with timer("silhouette"):
            _, Vp = model.posed(x)
        cam_idx, model_idx, pixels, weights = [], [], [], []
        for ci, (cam, target) in enumerate(zip(cameras, targets)):
            if target is None:
                continue
            with timer("silhouette"):
                rim = model.renderer.render(Vp, cam).rim
                rim_idx, rim_uv = rim.vertex_ids, rim.uv
            if rim_idx.size == 0:
                continue
            with timer("correspond"):
                mi, uv, w = views.match(rim_idx, rim_uv, target, settings)
            cam_idx.append(np.full(mi.size, ci))
            model_idx.append(mi)
            pixels.append(uv)
            weights.append(w)
        if not cam_idx or sum(a.size for a in cam_idx) < 12:
            break
        with timer("solve"):
            corr = LineCorrespondences.from_pixels(cameras, np.concatenate(cam_idx), np.concatenate(model_idx),
                                                   np.concatenate(pixels), np.concatenate(weights))
            sol = solve_pose(model.skin, corr, x, settings.solver, prior)
        iterations += sol.iterations
        step = np.abs(model.chain.local(x, sol.pose)).max()
        x = sol.pose
        if step < settings.icp_tolerance:
            break
    return x, iterations


def silhouette_ious(model: BodyModel, cameras: Sequence[Camera], targets: Sequence[views.ViewTarget | None],
                    x: np.ndarray, timer: StageTimer) -> np.ndarray:
    """(C,) IoU of the projected model with each camera's segmentation (NaN where there is none)."""
    with timer("silhouette"):
        _, Vp = model.posed(x)
        out = np.full(len(cameras), np.nan)
        for ci, (cam, target) in enumerate(zip(cameras, targets)):
            if target is not None:
                out[ci] = mask_iou(model.renderer.render(Vp, cam).mask, target.mask)
    return out


def segment_all(model: BodyModel, cameras: Sequence[Camera], images: Sequence[np.ndarray | None],
                plates: Sequence[np.ndarray | None] | None, x: np.ndarray, settings: TrackerSettings,
                timer: StageTimer) -> list[views.ViewTarget | None]:
    """Segment every camera's image with the model projected in pose ``x`` as the shape prior."""
    with timer("silhouette"):
        _, Vp = model.posed(x)
        priors = [model.renderer.render(Vp, cam).mask for cam in cameras]
    targets: list[views.ViewTarget | None] = []
    with timer("segment"):
        for ci, image in enumerate(images):
            if image is None:
                targets.append(None)
                continue
            plate = plates[ci] if plates is not None else None
            targets.append(views.segment_view(image, priors[ci], plate, settings))
    return targets


def track_frame(model: BodyModel, cameras: Sequence[Camera], images: Sequence[np.ndarray | None],
                plates: Sequence[np.ndarray | None] | None, frame: int, x_pred: np.ndarray,
                settings: TrackerSettings, timer: StageTimer | None = None,
                prior_pose: np.ndarray | None = None) -> FrameResult:
    """Track one frame from the predicted pose ``x_pred`` ((P,) pose vector); the temporal prior pulls
    towards ``prior_pose`` (default: the prediction)."""
    timer = timer or StageTimer()
    # include what the timer already holds (reading, initialisation, an earlier pass over this frame)
    t0 = time.perf_counter() - sum(v for k, v in timer.seconds.items() if k != "total")
    weights = prior_weights(model, settings)
    pull = x_pred if prior_pose is None else prior_pose
    prior = TemporalPrior(pose=pull.copy(), weights=weights) if np.any(weights > 0) else None
    x = x_pred.copy()
    iterations = 0
    targets: list[views.ViewTarget | None] = []
    for _ in range(max(1, settings.outer_iterations)):
        targets = segment_all(model, cameras, images, plates, x, settings, timer)
        x, it = fit_to_targets(model, cameras, targets, x, prior, settings, timer)
        iterations += it
    ious = silhouette_ious(model, cameras, targets, x, timer)
    error = float(1.0 - np.nanmean(ious)) if np.any(np.isfinite(ious)) else 1.0
    tried = 0
    if settings.samples > 1 and error > settings.resample_error:
        x, error, ious, it, tried = resample(model, cameras, targets, x, prior, settings, timer)
        iterations += it
    timer.seconds["total"] = time.perf_counter() - t0
    return FrameResult(frame=frame, pose=x, iou=ious, error=error, iterations=iterations,
                       timings=dict(timer.seconds), samples_tried=tried)


def resample(model: BodyModel, cameras, targets, x, prior, settings: TrackerSettings, timer: StageTimer):
    """Sampling of neighbouring start poses (§2.4): keep the one with the smallest silhouette error."""
    chain = model.chain
    spreads = np.full(chain.layout.size, np.deg2rad(settings.sample_spread_deg))
    spreads[3:6] = settings.sample_spread_m
    spent = [0]

    def solve(start):
        pose, it = fit_to_targets(model, cameras, targets, start, prior, settings, timer)
        spent[0] += it
        return pose

    def error_of(pose):
        ious = silhouette_ious(model, cameras, targets, pose, timer)
        return float(1.0 - np.nanmean(ious))

    result = best_of_samples(chain, x, solve, error_of, spreads, settings.samples, seed=settings.seed)
    best = result.best
    ious = silhouette_ious(model, cameras, targets, best, timer)
    return best, float(result.best_error), ious, spent[0], len(result.starts)
