"""The tracker as a generator: one :class:`FrameResult` per frame, in order.

The caller reads the footage (``read_images(frame) -> list of (H, W, 3) uint8 RGB or None per camera``)
and consumes results as they come (bakes keyframes, writes files), so stopping the generator early
loses nothing already yielded.
"""

from __future__ import annotations

import functools
from dataclasses import replace
from typing import Callable, Generator, Iterator, Sequence

import numpy as np

from ..camera import Camera
from ..jobs import CancelRequested, Pending
from ..segmentation import foreground_masks
from .frame import track_frame
from .initialise import TrackingError, search_candidates
from .leg_mirror import leg_sides, mirrored_thigh, switched_sides
from .model import BodyModel
from .result import FrameResult
from .settings import TrackerSettings, with_icp_iterations
from .skirt_model import ClothState
from .timing import StageTimer


def predict(model: BodyModel, history: Sequence[np.ndarray], settings: TrackerSettings) -> np.ndarray:
    """(P,) predicted pose from the last poses (constant velocity when enabled), clamped to the limits."""
    chain = model.chain
    if len(history) >= 2 and settings.velocity_prediction:
        delta = chain.local(history[-2], history[-1])
        return chain.clamp(chain.retract(history[-1], delta))
    return history[-1].copy()


def first_frame(model: BodyModel, cameras, images, plates, frame: int, x: np.ndarray, settings: TrackerSettings,
                timer: StageTimer) -> FrameResult:
    """A frame without history, fitted from ``x`` and then once more from its own result (steady state)."""
    neutral = x.copy()
    neutral[6:] = 0.0
    result = track_frame(model, cameras, images, plates, frame, x, settings, timer, prior_pose=neutral)
    neutral[:6] = result.pose[:6]
    return track_frame(model, cameras, images, plates, frame, result.pose, settings, timer, prior_pose=neutral,
                       cloth=ClothState.after(result.skirt))


def track(model: BodyModel, cameras: Sequence[Camera], read_images: Callable[[int], Sequence[np.ndarray | None]],
          frames: Sequence[int], settings: TrackerSettings | None = None,
          plates: Sequence[np.ndarray | None] | None = None, start_pose: np.ndarray | None = None,
          report_pending: bool = False) -> Iterator[FrameResult | Pending]:
    """Track ``frames`` in order, yielding each frame's result as soon as it is known.

    Args:
        model: the subject (chain, skin, faces, skirt).
        cameras: the calibrated cameras, in the order ``read_images`` returns images.
        read_images: frame number -> one image (or None when missing) per camera.
        frames: frame numbers to track, consecutive.
        plates: one clean background plate (or None) per camera.
        start_pose: (P,) pose of the first frame's prediction; found automatically when None.
        report_pending: also yield a :class:`~drapecap.core.jobs.Pending` for every frame tracked while the
            automatic start's hypotheses are still undecided (so a UI can show progress and cancel).

    Throwing :class:`~drapecap.core.jobs.CancelRequested` in stops the run after yielding the frames
    tracked but not yet yielded (the best start so far).
    """
    settings = settings or TrackerSettings()
    tilt = settings.tilt
    first_settings = replace(
        with_icp_iterations(settings, settings.first_icp_iterations),
        priors=replace(settings.priors, angle_weight=settings.priors.neutral_weight, root_rotation_weight=0.0,
                       root_weight=0.0),
        tilt=replace(tilt, search_deg=tilt.search_deg if tilt.first_search_deg is None else tilt.first_search_deg))
    hypotheses: list[list[FrameResult]] | None = None  # competing starts, each with its results so far
    previous_images: list[np.ndarray | None] = []
    try:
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
                if start_pose is not None:
                    starts = [start_pose.copy()]
                else:
                    later = [list(read_images(f)) for f in frames[1:1 + settings.start.vote_frames]]
                    search = search_candidates(model, cameras, images, plates, settings, timer, later)
                    starts = yield from _ticks(search, frame, report_pending)
                fit = functools.partial(first_frame, model, cameras, images, plates, frame,
                                        settings=first_settings, timer=timer)
                fitted = yield from _fitted_starts(fit, starts, frame, report_pending)
                if start_pose is None and settings.start.mirrored_thigh_starts and model.skirt is not None:
                    pairs = [(r.pose, side) for r in fitted for side in leg_sides(model.chain)]
                    mirrored = yield from _fitted_starts(fit, [mirrored_thigh(model.chain, x, side)
                                                               for x, side in pairs], frame, report_pending)
                    fitted += [r for r, (x, side) in zip(mirrored, pairs)
                               if switched_sides(model.chain, x, r.pose, side)]
                hypotheses = [[r] for r in fitted]
            else:
                with timer("segment"):
                    transient = settings.segmentation.transient_filter
                    previous = foreground_masks(previous_images, plates) if transient else None
                for results in hypotheses:
                    history = [r.pose for r in results[-2:]]
                    results.append(track_frame(model, cameras, images, plates, frame,
                                               predict(model, history, settings), settings, timer,
                                               cloth=ClothState.after(results[-1].skirt), previous=previous))
            previous_images = images
            if len(hypotheses) > 1 and not _decided(hypotheses, settings):
                if report_pending:
                    yield Pending(frame, f"{len(hypotheses)} start hypotheses")
                continue
            if len(hypotheses) > 1:
                hypotheses = [_chosen(hypotheses, settings)]
                yield from hypotheses[0][:-1]
            result = hypotheses[0][-1]
            result.timings = dict(timer.seconds)  # includes the competing hypotheses' work on this frame
            result.timings["total"] = sum(v for k, v in timer.seconds.items() if k != "total")
            hypotheses[0] = hypotheses[0][-2:]
            yield result
    except CancelRequested:
        pass
    if hypotheses is not None and len(hypotheses) > 1:  # stopped or ended before the starts were told apart
        yield from _chosen(hypotheses, settings)


def _ticks(search: Generator[None, None, list[np.ndarray]], frame: int, report: bool
           ) -> Generator[Pending, None, list[np.ndarray]]:
    """Run the first frame's search, turning its ticks into Pending markers when ``report``; its result."""
    while True:
        try:
            next(search)
        except StopIteration as done:
            return done.value
        if report:
            yield Pending(frame, "searching the first pose")


def _fitted_starts(fit: Callable[[np.ndarray], FrameResult], starts: Sequence[np.ndarray], frame: int,
                   report: bool) -> Generator[Pending, None, list[FrameResult]]:
    """Each start's first-frame fit, in order; a Pending marker after each one when ``report``."""
    fitted = []
    for x in starts:
        fitted.append(fit(x))
        if report:
            yield Pending(frame, f"fitted start pose {len(fitted)} of {len(starts)}")
    return fitted


def _mean_error(results: list[FrameResult]) -> float:
    return float(np.mean([r.error for r in results]))


def _chosen(hypotheses: list[list[FrameResult]], settings: TrackerSettings) -> list[FrameResult]:
    """The first (best-fitting) start, unless another one's mean silhouette error is lower by the margin."""
    best = min(hypotheses, key=_mean_error)
    return best if _mean_error(hypotheses[0]) - _mean_error(best) > settings.start.margin else hypotheses[0]


def _decided(hypotheses: list[list[FrameResult]], settings: TrackerSettings) -> bool:
    """Whether the competing starts can be told apart: one's mean silhouette error is clearly the lowest
    after ``settings.start.min_frames``, or ``settings.start.max_frames`` frames have been tracked."""
    n = len(hypotheses[0])
    if n >= settings.start.max_frames:
        return True
    if n < settings.start.min_frames:
        return False
    errors = sorted(_mean_error(rs) for rs in hypotheses)
    return errors[1] - errors[0] > settings.start.margin
