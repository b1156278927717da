"""The tracker as a generator: one :class:`FrameResult` per frame, in order.

The caller reads the footage (``read_images(frame) -> list of (H, W, 3) uint8 RGB or None per camera``)
and consumes results as they come (bakes keyframes, writes files), so stopping the generator early
loses nothing already yielded.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Callable, Iterator, Sequence

import cv2
import numpy as np

from ..camera import Camera
from .frame import StageTimer, fit_to_targets, neutral_prior, silhouette_ious, track_frame
from .initialise import heading_candidates, silhouette_centre
from .model import BodyModel
from .result import FrameResult
from .settings import TrackerSettings
from . import views


class TrackingError(RuntimeError):
    """The tracker cannot start (e.g. the subject is not visible in enough cameras)."""


def predict(model: BodyModel, history: Sequence[np.ndarray], settings: TrackerSettings) -> np.ndarray:
    """(P,) predicted pose from the last poses (constant velocity when enabled), clamped to the limits."""
    chain = model.chain
    if len(history) >= 2 and settings.velocity_prediction:
        delta = chain.local(history[-2], history[-1])
        return chain.clamp(chain.retract(history[-1], delta))
    return history[-1].copy()


def initial_pose(model: BodyModel, cameras: Sequence[Camera], images: Sequence[np.ndarray | None],
                 plates: Sequence[np.ndarray | None] | None, settings: TrackerSettings,
                 timer: StageTimer) -> np.ndarray:
    """First-frame pose guess: the better of :func:`initial_candidates` by silhouette error."""
    return initial_candidates(model, cameras, images, plates, settings, timer)[0]


def initial_candidates(model: BodyModel, cameras: Sequence[Camera], images: Sequence[np.ndarray | None],
                       plates: Sequence[np.ndarray | None] | None, settings: TrackerSettings,
                       timer: StageTimer) -> list[np.ndarray]:
    """First-frame pose guesses: the rest pose at the silhouettes' centre fitted at several headings and
    hip / knee flexions; returns the best fit and the best fit turned by 180 deg about the vertical, the
    better one first. A subject standing straight looks much the same from behind (only the feet and
    the knees' bending direction tell), so the tracker keeps both until the first frame is fitted."""
    masks = [views.foreground_mask(img, plates[i] if plates is not None else None)
             if img is not None else None for i, img in enumerate(images)]
    usable = [(c, m) for c, m in zip(cameras, masks) if m is not None and m.any()]
    if len(usable) < 2:
        raise TrackingError(f"the subject is visible in {len(usable)} camera(s) on the first frame; "
                            "at least two (with background plates, or a start pose) are needed")
    centre = silhouette_centre([c for c, _ in usable], [m for _, m in usable])
    targets = [initial_target(img, m, plates[i] if plates is not None else None, settings)
               for i, (img, m) in enumerate(zip(images, masks))]
    coarse = replace(settings, icp_iterations=max(2, settings.icp_iterations // 3))

    def solve(x, s=settings):
        return fit_to_targets(model, cameras, targets, x, neutral_prior(model, x, settings.neutral_weight), s, timer)[0]

    def error(x):
        return 1.0 - float(np.nanmean(silhouette_ious(model, cameras, targets, x, timer)))

    fits = [solve(x, coarse) for x in heading_candidates(model.chain, model.rest_centroid(), centre, settings.headings)]
    order = np.argsort([error(x) for x in fits])
    # The rest pose's straight legs are far from most first frames (mid-stride, knees up): try a grid of
    # hip and knee flexions at the two best headings, refine the best few fully.
    starts = [leg for i in order[:2] for leg in leg_grid(model.chain, fits[i], settings)]
    coarse_fits = [solve(x, coarse) for x in starts]
    best_few = np.argsort([error(x) for x in coarse_fits])[:3]
    refined = [solve(coarse_fits[i]) for i in best_few]
    best = min(refined, key=error)
    turn = np.zeros(model.chain.layout.size)
    turn[2] = np.pi
    turned = solve(model.chain.retract(best, turn))
    return sorted([best, turned], key=error)


def initial_target(image: np.ndarray | None, mask: np.ndarray | None, plate: np.ndarray | None,
                   settings: TrackerSettings) -> views.ViewTarget | None:
    """First-frame target of one view: the plate difference refined by the level-set segmentation
    (started from the difference grown by a few pixels), which is cleaner in shadows."""
    if image is None or mask is None or not mask.any():
        return None
    if settings.segment:
        grown = cv2.dilate(mask.astype(np.uint8), np.ones((9, 9), np.uint8)).astype(bool)
        return views.segment_view(image, grown, plate, settings)
    return views.target_from_mask(mask)


def leg_grid(chain, x: np.ndarray, settings: TrackerSettings) -> list[np.ndarray]:
    """Start poses with every combination of the grid's hip flexions and knee flexions on both legs.

    Uses the DoF names ``thigh.<side>:0`` (hip flexion) and ``shin.<side>:0`` (knee flexion) of the
    subject chain; chains without them get ``x`` alone.
    """
    lay = chain.layout
    names = [f"{j}.{s}:0" for s in ("L", "R") for j in ("thigh", "shin")]
    try:
        idx = [lay.index(n) for n in names]
    except Exception:
        return [x]
    out = []
    hips = np.deg2rad(settings.initial_hip_grid_deg)
    knees = np.deg2rad(settings.initial_knee_grid_deg)
    for hl in hips:
        for kl in knees:
            for hr in hips:
                for kr in knees:
                    y = x.copy()
                    y[idx] = [hl, kl, hr, kr]
                    out.append(chain.clamp(y))
    return out


def first_frame(model: BodyModel, cameras, images, plates, frame: int, x: np.ndarray, settings: TrackerSettings,
                timer: StageTimer) -> FrameResult:
    """A frame without history, fitted from ``x`` and then once more from its own result (steady state)."""
    neutral = x.copy()
    neutral[6:] = 0.0
    result = track_frame(model, cameras, images, plates, frame, x, settings, timer, prior_pose=neutral)
    neutral[:6] = result.pose[:6]
    return track_frame(model, cameras, images, plates, frame, result.pose, settings, timer, prior_pose=neutral)


def track(model: BodyModel, cameras: Sequence[Camera], read_images: Callable[[int], Sequence[np.ndarray | None]],
          frames: Sequence[int], settings: TrackerSettings | None = None,
          plates: Sequence[np.ndarray | None] | None = None, start_pose: np.ndarray | None = None
          ) -> Iterator[FrameResult]:
    """Track ``frames`` in order, yielding each frame's result as soon as it is known.

    Args:
        model: the subject (chain, skin, faces).
        cameras: the calibrated cameras, in the order ``read_images`` returns images.
        read_images: frame number -> one image (or None when missing) per camera.
        frames: frame numbers to track, consecutive.
        plates: one clean background plate (or None) per camera.
        start_pose: (P,) pose of the first frame's prediction; found automatically when None.
    """
    settings = settings or TrackerSettings()
    first_settings = replace(settings, prior_angle_weight=settings.neutral_weight, prior_root_rotation_weight=0.0,
                             prior_root_weight=0.0, icp_iterations=3 * settings.icp_iterations)
    hypotheses: list[list[FrameResult]] | None = None  # competing starts, each with its results so far
    for frame in frames:
        timer = StageTimer()
        with timer("read"):
            images = list(read_images(frame))
        if len(images) != len(cameras):
            raise TrackingError(f"frame {frame}: {len(images)} images for {len(cameras)} cameras")
        if hypotheses is None:
            # A start pose is only a rough guess: no pull towards it but a weak one towards anatomical
            # neutral, and more time to converge. Without one, the automatic guesses (a pose and the same
            # turned round) are all tracked until their silhouette errors tell them apart.
            starts = [start_pose.copy()] if start_pose is not None else initial_candidates(
                model, cameras, images, plates, settings, timer)
            hypotheses = [[first_frame(model, cameras, images, plates, frame, x, first_settings, timer)]
                          for x in starts]
        else:
            for results in hypotheses:
                history = [r.pose for r in results[-2:]]
                results.append(track_frame(model, cameras, images, plates, frame, predict(model, history, settings),
                                           settings, timer))
        if len(hypotheses) > 1 and not _decided(hypotheses, settings):
            continue
        if len(hypotheses) > 1:
            hypotheses = [_chosen(hypotheses, settings)]
            yield from hypotheses[0][:-1]
        result = hypotheses[0][-1]
        result.timings = dict(timer.seconds)  # includes the competing hypotheses' work on this frame
        result.timings["total"] = sum(v for k, v in timer.seconds.items() if k != "total")
        hypotheses[0] = hypotheses[0][-2:]
        yield result
    if hypotheses is not None and len(hypotheses) > 1:  # the take ended before the starts were told apart
        yield from _chosen(hypotheses, settings)


def _mean_error(results: list[FrameResult]) -> float:
    return float(np.mean([r.error for r in results]))


def _chosen(hypotheses: list[list[FrameResult]], settings: TrackerSettings) -> list[FrameResult]:
    """The first (best-fitting) start, unless another one's mean silhouette error is lower by the margin."""
    best = min(hypotheses, key=_mean_error)
    return best if _mean_error(hypotheses[0]) - _mean_error(best) > settings.start_margin else hypotheses[0]


def _decided(hypotheses: list[list[FrameResult]], settings: TrackerSettings) -> bool:
    """Whether the competing starts can be told apart: one's mean silhouette error is clearly the lowest
    after ``start_min_frames``, or ``start_max_frames`` frames have been tracked."""
    n = len(hypotheses[0])
    if n >= settings.start_max_frames:
        return True
    if n < settings.start_min_frames:
        return False
    errors = sorted(_mean_error(rs) for rs in hypotheses)
    return errors[1] - errors[0] > settings.start_margin
