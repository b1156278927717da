"""The wind search (paper §3-4): with the pose fixed, wind directions and forces around the current estimate are
draped and the one with the smallest silhouette error kept; the next alternation fits the pose with it."""

from __future__ import annotations

import numpy as np

from ..correspondence import silhouette_error
from ..cloth import Wind
from .fit import pose_model, silhouette_ious
from .model import BodyModel, PosedModel
from .settings import TrackerSettings
from .skirt_model import ClothState
from .timing import StageTimer


def estimate_wind(model: BodyModel, cameras, targets, posed: PosedModel, ious: np.ndarray,
                  settings: TrackerSettings, timer: StageTimer) -> tuple[PosedModel, np.ndarray]:
    """Wind sampling (paper §3-4): with the pose fixed, try wind directions and forces around the current
    estimate (and no wind) and keep the draping with the smallest silhouette error.

    A coordinate search: each round tries the direction turned by +-``settings.wind.turn_deg`` and the force
    changed by +-``settings.wind.force_step_deg``; the step sizes halve when nothing improves.
    """
    best, best_ious = posed, ious
    best_err = silhouette_error(ious)
    wind = posed.skirt.wind if posed.skirt is not None else None
    heading = wind_heading(wind) if wind is not None else 0.0
    force = wind.force_deg if wind is not None else 0.0
    turn, step = settings.wind.turn_deg, settings.wind.force_step_deg
    tried: set[tuple[float, float]] = {(round(heading, 3), round(force, 3))}
    start = posed.skirt.result.draped_local if posed.skirt is not None else None
    for _ in range(settings.wind.rounds):
        improved = False
        candidates = [(heading + turn, force), (heading - turn, force), (heading, force + step),
                      (heading, max(0.0, force - step))]
        if force == 0.0:  # no wind yet: every direction is a neighbour
            candidates = [(h, step) for h in np.arange(0.0, 360.0, max(settings.wind.turn_deg, 1.0))]
        for h, f in candidates:
            f = min(f, settings.wind.max_force_deg)
            key = (round(h % 360.0, 3), round(f, 3))
            if key in tried:
                continue
            tried.add(key)
            trial = pose_model(model, posed.x, ClothState(wind=wind_from(h, f), start=start),
                               settings.cloth, timer)
            trial_ious = silhouette_ious(model, cameras, targets, trial, timer)
            err = silhouette_error(trial_ious)
            # a lifted skirt is explained by the legs under it or by wind: wind must earn its keep
            if err < best_err - settings.wind.min_gain:
                best, best_ious, best_err, improved = trial, trial_ious, err, True
        if improved:
            w = best.skirt.wind
            heading, force = (wind_heading(w), w.force_deg) if w is not None else (heading, 0.0)
        else:
            turn, step = turn / 2, step / 2
    return best, best_ious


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
