"""The first frame without a start pose (the paper starts from a known one): the subject placed where the
views' silhouettes meet, rest poses at a ring of headings with a few leg configurations fitted on downscaled
images, a grid of hip and knee flexions at the two best headings, the best refined at full size.

The first frame's root is found from the foreground masks (made consistent in time and across views first,
core.segmentation.consistent_masks): the rays through each camera's mask centroid are intersected in the
least-squares sense (the body's centroid) and the rest-pose model is moved there.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Generator, Sequence

import cv2
import numpy as np

from ..camera import Camera, intersect_rays
from ..cloth import DrapeParams
from ..correspondence import ViewTarget, silhouette_error, target_from_mask
from ..kinematics.chain import KinematicChain
from ..kinematics.twist import exp_so3, log_se3
from ..segmentation import foreground_masks, hull_masks, segment_mask, temporal_vote
from .fit import fit_to_targets, pose_model, silhouette_ious
from .model import BodyModel
from .priors import neutral_prior
from .settings import TrackerSettings, with_icp_iterations
from .timing import StageTimer


class TrackingError(RuntimeError):
    """The tracker cannot start (e.g. the subject is not visible in enough cameras)."""


def mask_centroid(mask: np.ndarray) -> np.ndarray | None:
    """(2,) pixel centroid (u, v) of a boolean (H, W) mask, None when empty."""
    v, u = np.nonzero(mask)
    if u.size == 0:
        return None
    return np.array([u.mean(), v.mean()])


def silhouette_centre(cameras: Sequence[Camera], masks: Sequence[np.ndarray]) -> np.ndarray:
    """(3,) world point whose projections best match the masks' centroids, metres."""
    origins, dirs = [], []
    for cam, mask in zip(cameras, masks):
        c = mask_centroid(mask)
        if c is None:
            continue
        o, d = cam.pixel_rays(c[None])
        if not np.all(np.isfinite(d)):
            continue
        origins.append(o)
        dirs.append(d[0])
    if len(origins) < 2:
        raise ValueError(f"the subject is visible in {len(origins)} camera(s); at least two are needed to place it")
    return intersect_rays(np.array(origins), np.array(dirs))


def heading_candidates(chain: KinematicChain, rest_centre: np.ndarray, target_centre: np.ndarray,
                       headings_deg: Sequence[float], up: np.ndarray = np.array([0.0, 0.0, 1.0])) -> list[np.ndarray]:
    """Pose vectors of the rest pose turned by each heading about ``up`` and moved so that
    ``rest_centre`` (the rest model's centroid, (3,) m) lands on ``target_centre`` ((3,) m)."""
    out = []
    for h in headings_deg:
        R = exp_so3(np.deg2rad(h) * np.asarray(up, float))
        M = np.eye(4)
        M[:3, :3] = R
        M[:3, 3] = np.asarray(target_centre, float) - R @ np.asarray(rest_centre, float)
        x = chain.rest_pose()
        x[:6] = log_se3(M)
        out.append(x)
    return out


def search_candidates(model: BodyModel, cameras: Sequence[Camera], images: Sequence[np.ndarray | None],
                      plates: Sequence[np.ndarray | None] | None, settings: TrackerSettings,
                      timer: StageTimer, later_images: Sequence[Sequence[np.ndarray | None]] = ()
                      ) -> Generator[None, None, list[np.ndarray]]:
    """First-frame pose guesses, yielding None after every fit (so a caller can show progress or stop)
    and returning the list; returns the best fit and the best fit turned by 180 deg about the vertical,
    the better one first. A subject standing straight looks much the same from behind (only the feet and
    the knees' bending direction tell), so the tracker keeps both until the first frame is fitted.

    The search runs on images downscaled to about ``settings.start.search_height_px`` rows: the rest pose placed at the
    silhouettes' centre at every heading, each with straight legs and a stride either way (a skirt makes
    the outline round, so only the legs tell the heading); at the two best headings a grid of hip and knee
    flexions and one leg raised (:func:`leg_grid`); the best ``settings.start.refined`` are refined at full
    resolution with the first frame's ICP budget and the best of those is kept.

    The plate differences are first made consistent (core.segmentation.consistent_masks): confirmed by the next
    frames' (``later_images``, one image list per frame) and by the other views' visual hull. Every fit of the
    search weights the pelvis' rim by ``settings.start.pelvis_rim_weight`` (when set) instead of
    ``settings.skirt.pelvis_rim_weight``.
    """
    if settings.start.pelvis_rim_weight is not None:
        settings = replace(settings, skirt=replace(settings.skirt, pelvis_rim_weight=settings.start.pelvis_rim_weight))
    masks = consistent_first_masks(cameras, images, plates, later_images, settings)
    usable = [(c, m) for c, m in zip(cameras, masks) if m is not None and m.any()]
    if len(usable) < 2:
        raise TrackingError(f"the subject is visible in {len(usable)} camera(s) on the first frame; "
                            "at least two (with background plates, or a start pose) are needed")
    centre = silhouette_centre([c for c, _ in usable], [m for _, m in usable])
    targets = [initial_target(img, m, plates[i] if plates is not None else None, settings)
               for i, (img, m) in enumerate(zip(images, masks))]
    scale = min(1.0, settings.start.search_height_px / max(c.size[1] for c in cameras))
    small_cams, small_targets = _downscaled(cameras, targets, scale)
    coarse = with_icp_iterations(settings, max(2, settings.icp.iterations // 3))

    def solve(x, s=settings, cams=cameras, tg=targets):
        prior = neutral_prior(model, x, settings.priors.neutral_weight)
        return fit_to_targets(model, cams, tg, x, prior, s, timer)[0].x

    def error(x, cams=cameras, tg=targets):
        return silhouette_error(silhouette_ious(model, cams, tg, pose_model(model, x, None, settings.cloth, timer),
                                                timer))

    def search(x):
        return solve(x, coarse, small_cams, small_targets)

    def search_error(x):
        return error(x, small_cams, small_targets)

    stride = np.deg2rad(settings.start.stride_deg)
    centre = _placed_centre(model, small_cams, centre, settings.cloth, timer)
    at_headings = [leg for x in heading_candidates(model.chain, model.rest_centroid(), centre, settings.start.headings)
                   for leg in _with_legs(model.chain, x, start_leg_configs(stride))]
    fits = []
    for x in at_headings:
        fits.append(search(x))
        yield
    errs = np.array([search_error(x) for x in fits]).reshape(len(settings.start.headings), -1).min(axis=1)
    best_headings = np.argsort(errs)[:2]
    # at the two best headings: a grid of hip and knee flexions, started from each heading's best fit
    k = len(fits) // len(settings.start.headings)
    per_heading = [fits[i * k:(i + 1) * k] for i in range(len(settings.start.headings))]
    starts = [leg for h in best_headings for leg in leg_grid(model.chain, per_heading[h][0], settings)]
    coarse_fits = []
    for x in starts:
        coarse_fits.append(search(x))
        yield
    coarse_fits += [f for h in best_headings for f in per_heading[h]]
    best_few = np.argsort([search_error(x) for x in coarse_fits])[:settings.start.refined]
    # refined with the first frame's own ICP budget: a fit stopped early ranks by how far it got, not by its basin
    refine = with_icp_iterations(settings, settings.first_icp_iterations)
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
    if not settings.start.consistent_masks:
        return masks
    masks = temporal_vote(masks, [differences(imgs) for imgs in later_images])
    return hull_masks(cameras, masks, voxel=settings.start.hull_voxel_m)


def _placed_centre(model: BodyModel, cameras: Sequence[Camera], centre: np.ndarray, drape: DrapeParams,
                   timer: StageTimer) -> np.ndarray:
    """Where to put the rest model's vertex centroid so that its *silhouettes'* centre lands on ``centre``
    ((3,) m, from the footage's masks). The two differ by metres' fractions for a body whose area is not
    spread like its vertices (a skirt adds outline around the hips): one correction step, measured on the
    rest model placed at ``centre`` with its masks' rays intersected like the footage's."""
    x = heading_candidates(model.chain, model.rest_centroid(), centre, [0.0])[0]
    posed = pose_model(model, x, None, drape, timer)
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
    if settings.segmentation.enabled:
        grown = cv2.dilate(mask.astype(np.uint8), np.ones((9, 9), np.uint8)).astype(bool)
        return target_from_mask(segment_mask(image, grown, plate, settings.segmentation.level_set))
    return target_from_mask(mask)


def leg_grid(chain, x: np.ndarray, settings: TrackerSettings) -> list[np.ndarray]:
    """Start poses with every combination of the grid's hip flexions and knee flexions on both legs, and each
    of ``settings.start.raised_legs_deg`` on either leg with either sign of the hip DoF (the other leg straight).

    Uses the DoF names ``thigh.<side>:0`` (hip flexion) and ``shin.<side>:0`` (knee flexion) of the
    subject chain; chains without them get ``x`` alone.
    """
    lay = chain.layout
    names = [f"{j}.{s}:0" for s in ("L", "R") for j in ("thigh", "shin")]
    try:
        idx = [lay.index(n) for n in names]
    except Exception:
        return [x]
    hips = np.deg2rad(settings.start.hip_grid_deg)
    knees = np.deg2rad(settings.start.knee_grid_deg)
    legs = [[hl, kl, hr, kr] for hl in hips for kl in knees for hr in hips for kr in knees]
    for hip, knee in np.deg2rad(np.reshape(settings.start.raised_legs_deg, (-1, 2))):
        for h in (hip, -hip):  # which sign of the DoF lifts the thigh forward depends on the rig
            legs += [[h, knee, 0.0, knees[0]], [0.0, knees[0], h, knee]]
    out = []
    for values in legs:
        y = x.copy()
        y[idx] = values
        out.append(chain.clamp(y))
    return out
