"""The tracker as a generator: one :class:`FrameResult` per frame, in order.

The caller reads the footage (``read_images(frame) -> list of (H, W, 3) uint8 RGB or None per camera``)
and consumes results as they come (bakes keyframes, writes files), so stopping the generator early
loses nothing already yielded.
"""

from __future__ import annotations

import functools
from dataclasses import replace
from typing import Callable, Generator, Iterator, Sequence

import cv2
import numpy as np

from ..camera import Camera
from ..jobs import CancelRequested, Pending
from ..correspondence import ViewTarget, silhouette_error, target_from_mask
from ..segmentation import foreground_masks, hull_masks, segment_mask, temporal_vote
from .frame import StageTimer, fit_to_targets, neutral_prior, pose_model, silhouette_ious, track_frame
from .initialise import heading_candidates, silhouette_centre
from .leg_mirror import leg_sides, mirrored_thigh, switched_sides
from .model import BodyModel
from .result import FrameResult
from .settings import TrackerSettings
from .skirt_model import ClothState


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
    """:func:`search_candidates` run to the end: the first frame's pose guesses."""
    search = search_candidates(model, cameras, images, plates, settings, timer)
    while True:
        try:
            next(search)
        except StopIteration as done:
            return done.value


def search_candidates(model: BodyModel, cameras: Sequence[Camera], images: Sequence[np.ndarray | None],
                      plates: Sequence[np.ndarray | None] | None, settings: TrackerSettings,
                      timer: StageTimer, later_images: Sequence[Sequence[np.ndarray | None]] = ()
                      ) -> Generator[None, None, list[np.ndarray]]:
    """First-frame pose guesses, yielding None after every fit (so a caller can show progress or stop)
    and returning the list; returns the best fit and the best fit turned by 180 deg about the vertical,
    the better one first. A subject standing straight looks much the same from behind (only the feet and
    the knees' bending direction tell), so the tracker keeps both until the first frame is fitted.

    The search runs on images downscaled to about ``settings.search_height_px`` rows: the rest pose placed at the
    silhouettes' centre at every heading, each with straight legs and a stride either way (a skirt makes
    the outline round, so only the legs tell the heading); at the two best headings a grid of hip and knee
    flexions and one leg raised (:func:`leg_grid`); the best ``settings.search_refined`` are refined at full
    resolution with the first frame's ICP budget and the best of those is kept.

    The plate differences are first made consistent (core.tracker.consistent_masks): confirmed by the next
    frames' (``later_images``, one image list per frame) and by the other views' visual hull. Every fit of the
    search weights the pelvis' rim by ``settings.search_pelvis_rim_weight`` (when set) instead of
    ``settings.pelvis_rim_weight``.
    """
    if settings.search_pelvis_rim_weight is not None:
        settings = replace(settings, pelvis_rim_weight=settings.search_pelvis_rim_weight)
    masks = consistent_first_masks(cameras, images, plates, later_images, settings)
    usable = [(c, m) for c, m in zip(cameras, masks) if m is not None and m.any()]
    if len(usable) < 2:
        raise TrackingError(f"the subject is visible in {len(usable)} camera(s) on the first frame; "
                            "at least two (with background plates, or a start pose) are needed")
    centre = silhouette_centre([c for c, _ in usable], [m for _, m in usable])
    targets = [initial_target(img, m, plates[i] if plates is not None else None, settings)
               for i, (img, m) in enumerate(zip(images, masks))]
    scale = min(1.0, settings.search_height_px / max(c.size[1] for c in cameras))
    small_cams, small_targets = _downscaled(cameras, targets, scale)
    coarse = replace(settings, icp_iterations=max(2, settings.icp_iterations // 3))

    def solve(x, s=settings, cams=cameras, tg=targets):
        return fit_to_targets(model, cams, tg, x, neutral_prior(model, x, settings.neutral_weight), s, timer)[0].x

    def error(x, cams=cameras, tg=targets):
        return silhouette_error(silhouette_ious(model, cams, tg, pose_model(model, x, None, timer), timer))

    def search(x):
        return solve(x, coarse, small_cams, small_targets)

    def search_error(x):
        return error(x, small_cams, small_targets)

    stride = np.deg2rad(settings.initial_stride_deg)
    centre = _placed_centre(model, small_cams, centre, timer)
    at_headings = [leg for x in heading_candidates(model.chain, model.rest_centroid(), centre, settings.headings)
                   for leg in _with_legs(model.chain, x, start_leg_configs(stride))]
    fits = []
    for x in at_headings:
        fits.append(search(x))
        yield
    errs = np.array([search_error(x) for x in fits]).reshape(len(settings.headings), -1).min(axis=1)
    best_headings = np.argsort(errs)[:2]
    # at the two best headings: a grid of hip and knee flexions, started from each heading's best fit
    k = len(fits) // len(settings.headings)
    per_heading = [fits[i * k:(i + 1) * k] for i in range(len(settings.headings))]
    starts = [leg for h in best_headings for leg in leg_grid(model.chain, per_heading[h][0], settings)]
    coarse_fits = []
    for x in starts:
        coarse_fits.append(search(x))
        yield
    coarse_fits += [f for h in best_headings for f in per_heading[h]]
    best_few = np.argsort([search_error(x) for x in coarse_fits])[:settings.search_refined]
    # refined with the first frame's own ICP budget: a fit stopped early ranks by how far it got, not by its basin
    refine = replace(settings, icp_iterations=settings.first_icp_iterations)
    refined = []
    for i in best_few:
        refined.append(solve(coarse_fits[i], refine))
        yield
    best = min(refined, key=error)
    turn = np.zeros(model.chain.layout.size)
    turn[2] = np.pi
    turned = solve(model.chain.retract(best, turn))
    return sorted([best, turned], key=error)


def consistent_first_masks(cameras: Sequence[Camera], images: Sequence[np.ndarray | None],
                           plates: Sequence[np.ndarray | None] | None,
                           later_images: Sequence[Sequence[np.ndarray | None]], settings: TrackerSettings
                           ) -> list[np.ndarray | None]:
    """The first frame's plate differences, kept where the next frames and the other views confirm them."""
    def differences(imgs):
        return foreground_masks(imgs, plates) or [None] * len(imgs)

    masks = differences(images)
    if not settings.consistent_first_masks:
        return masks
    masks = temporal_vote(masks, [differences(imgs) for imgs in later_images])
    return hull_masks(cameras, masks, voxel=settings.hull_voxel_m)


def _placed_centre(model: BodyModel, cameras: Sequence[Camera], centre: np.ndarray, timer: StageTimer) -> np.ndarray:
    """Where to put the rest model's vertex centroid so that its *silhouettes'* centre lands on ``centre``
    ((3,) m, from the footage's masks). The two differ by metres' fractions for a body whose area is not
    spread like its vertices (a skirt adds outline around the hips): one correction step, measured on the
    rest model placed at ``centre`` with its masks' rays intersected like the footage's."""
    x = heading_candidates(model.chain, model.rest_centroid(), centre, [0.0])[0]
    posed = pose_model(model, x, None, timer)
    with timer("silhouette"):
        masks = [model.mask(posed, c) for c in cameras]
    try:
        seen = silhouette_centre(cameras, masks)
    except ValueError:
        return centre
    return centre - (seen - centre)


def _downscaled(cameras: Sequence[Camera], targets: Sequence[ViewTarget | None], scale: float
                ) -> tuple[list[Camera], list[ViewTarget | None]]:
    """Cameras and segmentation targets at ``scale`` times the resolution (area-averaged masks)."""
    if scale >= 1.0:
        return list(cameras), list(targets)
    cams, out = [], []
    for cam, t in zip(cameras, targets):
        size = (max(8, round(cam.size[0] * scale)), max(8, round(cam.size[1] * scale)))
        cams.append(cam.resized(size))
        out.append(None if t is None else target_from_mask(
            cv2.resize(t.mask.astype(np.float32), size, interpolation=cv2.INTER_AREA) >= 0.5))
    return cams, out


def _with_legs(chain, x: np.ndarray, configs: Sequence[dict[str, float]]) -> list[np.ndarray]:
    """``x`` with each config's DoFs set ({"thigh.L:0": rad, ...}); DoFs the chain lacks are ignored."""
    names = set(chain.layout.names)
    out = []
    for config in configs:
        y = x.copy()
        for name, value in config.items():
            if name in names:
                y[chain.layout.index(name)] = value
        out.append(chain.clamp(y))
    return out


def start_leg_configs(angle: float) -> list[dict[str, float]]:
    """Leg configurations tried at every heading: straight, a stride either way (hip flexion +-angle) and
    the legs spread sideways (abduction ``angle``). A skirt hides the thighs, so a sideways spread looks
    like a stride seen from 90 degrees off: both must be tried for the heading to be told."""
    return [{}, {"thigh.L:0": angle, "thigh.R:0": -angle}, {"thigh.L:0": -angle, "thigh.R:0": angle},
            {"thigh.L:1": angle, "thigh.R:1": angle}]


def initial_target(image: np.ndarray | None, mask: np.ndarray | None, plate: np.ndarray | None,
                   settings: TrackerSettings) -> ViewTarget | None:
    """First-frame target of one view: the plate difference refined by the level-set segmentation
    (started from the difference grown by a few pixels), which is cleaner in shadows."""
    if image is None or mask is None or not mask.any():
        return None
    if settings.segment:
        grown = cv2.dilate(mask.astype(np.uint8), np.ones((9, 9), np.uint8)).astype(bool)
        return target_from_mask(segment_mask(image, grown, plate, settings.segmentation))
    return target_from_mask(mask)


def leg_grid(chain, x: np.ndarray, settings: TrackerSettings) -> list[np.ndarray]:
    """Start poses with every combination of the grid's hip flexions and knee flexions on both legs, and each
    of ``settings.initial_raised_legs_deg`` on either leg with either sign of the hip DoF (the other leg straight).

    Uses the DoF names ``thigh.<side>:0`` (hip flexion) and ``shin.<side>:0`` (knee flexion) of the
    subject chain; chains without them get ``x`` alone.
    """
    lay = chain.layout
    names = [f"{j}.{s}:0" for s in ("L", "R") for j in ("thigh", "shin")]
    try:
        idx = [lay.index(n) for n in names]
    except Exception:
        return [x]
    hips = np.deg2rad(settings.initial_hip_grid_deg)
    knees = np.deg2rad(settings.initial_knee_grid_deg)
    legs = [[hl, kl, hr, kr] for hl in hips for kl in knees for hr in hips for kr in knees]
    for hip, knee in np.deg2rad(np.reshape(settings.initial_raised_legs_deg, (-1, 2))):
        for h in (hip, -hip):  # which sign of the DoF lifts the thigh forward depends on the rig
            legs += [[h, knee, 0.0, knees[0]], [0.0, knees[0], h, knee]]
    out = []
    for values in legs:
        y = x.copy()
        y[idx] = values
        out.append(chain.clamp(y))
    return out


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
    first_settings = replace(settings, prior_angle_weight=settings.neutral_weight, prior_root_rotation_weight=0.0,
                             prior_root_weight=0.0,
                             icp_iterations=settings.first_icp_iterations,
                             tilt_search_deg=settings.tilt_search_deg if settings.first_tilt_search_deg is None
                             else settings.first_tilt_search_deg)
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
                    later = [list(read_images(f)) for f in frames[1:1 + settings.first_vote_frames]]
                    search = search_candidates(model, cameras, images, plates, settings, timer, later)
                    starts = yield from _ticks(search, frame, report_pending)
                fit = functools.partial(first_frame, model, cameras, images, plates, frame,
                                        settings=first_settings, timer=timer)
                fitted = yield from _fitted_starts(fit, starts, frame, report_pending)
                if start_pose is None and settings.mirrored_thigh_starts and model.skirt is not None:
                    pairs = [(r.pose, side) for r in fitted for side in leg_sides(model.chain)]
                    mirrored = yield from _fitted_starts(fit, [mirrored_thigh(model.chain, x, side)
                                                               for x, side in pairs], frame, report_pending)
                    fitted += [r for r, (x, side) in zip(mirrored, pairs)
                               if switched_sides(model.chain, x, r.pose, side)]
                hypotheses = [[r] for r in fitted]
            else:
                with timer("segment"):
                    previous = foreground_masks(previous_images, plates) if settings.transient_filter else None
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
