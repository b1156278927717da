"""One frame of the tracker (paper §4, Fig. 11): segmentation -> ICP and pose -> draping and wind -> repeat.

Starting from the predicted pose, each view is segmented with the projected model (legs and skirt) as the shape
prior (§2.2, core/segmentation); the model's rim is matched to the segmented contours and the pose solved from
all views at once, the skirt re-draped on every pose (§2.3-2.4, §4; core.tracker.fit); with the pose fixed the
wind is searched (§3-4, core.tracker.wind_search) and, where configured, the hidden pelvis' tilt
(core.tracker.pelvis_tilt); then the segmentation is redone from the new pose, ``outer_iterations`` times. When the
silhouettes still disagree, neighbouring start poses are sampled (§2.4) and the best kept.
"""

from __future__ import annotations

import time
from typing import Sequence

import numpy as np

from ..camera import Camera
from ..correspondence import ViewTarget, silhouette_error, target_from_mask
from ..segmentation import broken_view, segment_mask, temporal_vote
from .fit import fit_to_targets, pose_model, resample, silhouette_ious
from .model import BodyModel, PosedModel
from .pelvis_tilt import search_pelvis_tilt
from .priors import tracking_prior
from .result import FrameResult
from .settings import TrackerSettings
from .skirt_model import ClothState
from .timing import StageTimer
from .wind_search import estimate_wind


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
    level_set = settings.segmentation.level_set if settings.segmentation.enabled else None  # None: plate difference
    masks: list[np.ndarray | None] = []
    with timer("segment"):
        for ci, image in enumerate(images):
            plate = plates[ci] if plates is not None else None
            masks.append(None if image is None else segment_mask(image, priors[ci], plate, level_set))
        if previous is not None and settings.segmentation.transient_filter:
            masks = temporal_vote(masks, [previous], radius_fraction=settings.segmentation.transient_radius)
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
                                                    settings.segmentation.broken_view_fraction) else im
                  for ci, im in enumerate(images)]
    # include what the timer already holds (reading, initialisation, an earlier pass over this frame)
    t0 = time.perf_counter() - sum(v for k, v in timer.seconds.items() if k != "total")
    prior = tracking_prior(model, settings, x_pred if prior_pose is None else prior_pose)
    posed = pose_model(model, x_pred, cloth, settings.cloth, timer)
    iterations = 0
    targets: list[ViewTarget | None] = []
    ious = np.full(len(cameras), np.nan)
    outer = max(1, settings.outer_iterations)
    for k in range(outer):  # paper Fig. 11
        # segmentation, the projected model as the shape prior (§2.2)
        targets = segment_all(model, cameras, images, plates, posed, settings, timer, previous)
        # ICP and pose, the skirt re-draped on every pose (§2.3-2.4, §4)
        posed, it = fit_to_targets(model, cameras, targets, posed.x, prior, settings, timer, posed.cloth)
        iterations += it
        ious = silhouette_ious(model, cameras, targets, posed, timer)
        # draping: the wind searched with the pose fixed; the next alternation fits the pose with it (§3-4)
        if model.skirt is not None and settings.wind.rounds > 0 and (k < outer - 1 or outer == 1):
            posed, ious = estimate_wind(model, cameras, targets, posed, ious, settings, timer)
        # the hidden pelvis' tilt, in the last alternations only
        tilt_here = k >= outer - settings.tilt.alternations
        if model.skirt is not None and settings.tilt.search_deg > 0 and tilt_here:
            posed, ious, it = search_pelvis_tilt(model, cameras, targets, posed, ious, prior, settings, timer)
            iterations += it
    # silhouettes still disagree: neighbouring start poses sampled, the best kept (§2.4)
    error = silhouette_error(ious)
    tried = 0
    if settings.icp.samples > 1 and error > settings.icp.resample_error and any(t is not None for t in targets):
        posed, error, ious, it, tried = resample(model, cameras, targets, posed, prior, settings, timer)
        iterations += it
    timer.seconds["total"] = time.perf_counter() - t0
    return FrameResult(frame=frame, pose=posed.x, iou=ious, error=error, iterations=iterations,
                       timings=dict(timer.seconds), samples_tried=tried, skirt=posed.skirt)
