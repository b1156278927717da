"""Two-region level-set segmentation with a shape prior (paper §2.2 eq. 9 and the shape term of §4).

Gradient descent of

    ∂tΦ = H'(Φ) ( log p1/p2 + ν div(∇Φ/|∇Φ|) + λ (Φ_shape − Φ) )

on a region of interest around the prior mask (the projected model of the current pose), Φ initialised
to the prior's signed distance Φ_shape (tracking assumption), p1 / p2 re-estimated every few steps
(``em_densities``). Narrow band: only pixels with |Φ| < 3ε + min(cfl·reinit_every, 3) (working px) are
updated between two re-initialisations; with the erf Heaviside H' is < 1.2 % of its peak beyond 3ε, so
this is the full-domain flow up to that factor (with "atan" the heavy tails are cut off the same way);
a front reaching the band edge waits there for the next re-initialisation.
The explicit step is dt = min(cfl / max|∂tΦ|, 0.2 / (H'(0) ν), 1 / (H'(0) λ)) (CFL and the
diffusion / relaxation stability limits).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import cv2
import numpy as np

from .em_densities import RegionDensities
from .finite_differences import curvature_from_values, interior_indices, pad_edge, refresh_padding, stencil
from .heaviside import heaviside, heaviside_derivative
from .params import LevelSetParams
from .region_of_interest import mask_roi
from .signed_distance import reinitialize, signed_distance


@dataclass
class SegmentationDiagnostics:
    """What the segmentation did.

    Attributes:
        roi: (x0, y0, x1, y1) half-open full-resolution pixel box processed, None for an empty prior.
        scale: working resolution / full resolution (1.0 = no downscaling).
        iterations: gradient-descent steps run.
        converged: the front speed fell below the tolerance before ``max_iterations``.
        front_speed: mean front motion over the last re-initialisation period, in working px per step
            (pixels that changed region / (contour length · steps)).
        plate_sigma: robust plate noise σ (colour units, working grid), None without a plate.
        plate_share: EM weight w of the plate component in p2, None without a plate.
        time_ms: wall-clock time of the whole call.
    """

    roi: tuple[int, int, int, int] | None
    scale: float
    iterations: int
    converged: bool
    front_speed: float
    plate_sigma: float | None
    plate_share: float | None
    time_ms: float


@dataclass
class SegmentationResult:
    """mask (H, W) bool object region; phi (H, W) float32 px (> 0 inside; −margin outside the ROI)."""

    mask: np.ndarray
    phi: np.ndarray
    diagnostics: SegmentationDiagnostics


def _check_inputs(image: np.ndarray, prior_mask: np.ndarray, plate: np.ndarray | None, name: str) -> None:
    if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
        raise ValueError(f"segment({name}): image must be (H, W, 3) uint8 RGB, got {image.shape} {image.dtype}")
    if prior_mask.shape != image.shape[:2]:
        raise ValueError(f"segment({name}): prior_mask shape {prior_mask.shape} != image size {image.shape[:2]}")
    if plate is not None and (plate.shape != image.shape or plate.dtype != np.uint8):
        raise ValueError(f"segment({name}): plate must match the image, (H, W, 3) uint8, got "
                         f"{plate.shape} {plate.dtype}")


def _working_grid(image: np.ndarray, plate: np.ndarray | None, shape_full: np.ndarray, max_pixels: int,
                  median: int) -> tuple[np.ndarray, np.ndarray | None, np.ndarray, float]:
    """Median-filter the image crop (aperture ``median``, 0 = off) and downscale the ROI crops to at most ``max_pixels`` (INTER_AREA); Φ_shape rescaled to working px."""
    h, w = shape_full.shape
    if median > 0:
        image = cv2.medianBlur(np.ascontiguousarray(image), median)
    scale = min(1.0, float(np.sqrt(max_pixels / float(h * w))))
    if scale >= 1.0:
        return image, plate, shape_full, 1.0
    size = (max(8, int(round(w * scale))), max(8, int(round(h * scale))))
    scale = 0.5 * (size[0] / w + size[1] / h)
    image = cv2.resize(image, size, interpolation=cv2.INTER_AREA)
    if plate is not None:
        plate = cv2.resize(plate, size, interpolation=cv2.INTER_AREA)
    return image, plate, cv2.resize(shape_full, size, interpolation=cv2.INTER_LINEAR) * scale, scale


def _evolve(phi_shape: np.ndarray, dens: RegionDensities, p: LevelSetParams,
            scale: float) -> tuple[np.ndarray, int, bool, float]:
    """Run the narrow-band gradient descent; returns (Φ (h, w) working px, steps, converged, front speed)."""
    eps = p.epsilon * scale          # full-resolution lengths on the working grid
    nu = p.nu * scale
    lam = p.shape_weight / scale
    dh0 = float(heaviside_derivative(0.0, eps, p.heaviside))
    dt_cap = min(0.2 / (dh0 * nu) if nu > 0 else np.inf, 1.0 / (dh0 * lam) if lam > 0 else np.inf)
    band_width = 3.0 * eps + min(p.cfl * p.reinit_every, 3.0)
    shape_flat = phi_shape.ravel()
    P = pad_edge(phi_shape)
    flat_P = P.ravel()
    inside = phi_shape > 0
    converged, speed, it = False, 0.0, 0
    band_u = band_p = data = target = None
    for it in range(1, p.max_iterations + 1):
        if band_u is None:           # (re)build the band after a re-initialisation
            rows, cols = np.nonzero(np.abs(P[1:-1, 1:-1]) < band_width)
            band_u = rows * phi_shape.shape[1] + cols
            band_p = interior_indices(phi_shape.shape, rows, cols)
            band_st = stencil(band_p, P.shape[1])
            target = shape_flat[band_u]
            data = None
        if (it - 1) % p.em_every == 0 or data is None:
            if (it - 1) % p.em_every == 0:
                w1 = (P[1:-1, 1:-1] > 0).ravel().astype(np.float64)
                w1[band_u] = heaviside(flat_P[band_p], eps, p.heaviside)
                dens.update(w1)
            data = dens.log_ratio(band_u)
        vals = flat_P[band_st]
        c = vals[0]
        force = data + lam * (target - c)
        if nu > 0:
            force += nu * curvature_from_values(vals)
        force *= heaviside_derivative(c, eps, p.heaviside)
        fmax = float(np.abs(force).max()) if force.size else 0.0
        if fmax < 1e-9:
            converged = True
            break
        flat_P[band_p] = c + min(p.cfl / fmax, dt_cap) * force
        refresh_padding(P)
        if it % p.reinit_every == 0:
            phi = reinitialize(P[1:-1, 1:-1])
            P[1:-1, 1:-1] = phi
            refresh_padding(P)
            band_u = None
            now = phi > 0
            length = np.count_nonzero(now[:, 1:] != now[:, :-1]) + np.count_nonzero(now[1:] != now[:-1])
            speed = float(np.count_nonzero(now != inside)) / (max(length, 1) * p.reinit_every)
            inside = now
            if it >= p.min_iterations and speed < p.tolerance:
                converged = True
                break
    return P[1:-1, 1:-1].copy(), it, converged, speed


def segment(image: np.ndarray, prior_mask: np.ndarray, params: LevelSetParams | None = None,
            plate: np.ndarray | None = None, name: str = "image") -> SegmentationResult:
    """Segment the object near ``prior_mask`` in one view.

    Args:
        image: (H, W, 3) uint8 RGB frame.
        prior_mask: (H, W) bool projected model silhouette of the current pose (shape prior and start).
        params: settings (defaults: ``LevelSetParams()``).
        plate: optional (H, W, 3) uint8 RGB clean background plate of the same camera.
        name: view name used in error messages.
    Returns:
        SegmentationResult with the (H, W) bool mask, Φ in full-resolution px and diagnostics.
    """
    t0 = time.perf_counter()
    p = params or LevelSetParams()
    image = np.asarray(image)
    prior_mask = np.asarray(prior_mask, bool)
    _check_inputs(image, prior_mask, plate, name)
    h_img, w_img = prior_mask.shape
    fill = -float(p.margin)
    roi = mask_roi(prior_mask, p.margin, p.margin_fraction)
    if roi is None:
        diag = SegmentationDiagnostics(None, 1.0, 0, True, 0.0, None, None, 1e3 * (time.perf_counter() - t0))
        return SegmentationResult(np.zeros((h_img, w_img), bool), np.full((h_img, w_img), fill, np.float32), diag)
    x0, y0, x1, y1 = roi
    shape_full = signed_distance(prior_mask[y0:y1, x0:x1])
    crop, crop_plate, phi_shape, scale = _working_grid(
        image[y0:y1, x0:x1], plate[y0:y1, x0:x1] if plate is not None else None, shape_full, p.max_pixels, p.median_filter)
    dens = RegionDensities(crop, crop_plate, p)
    phi, steps, converged, speed = _evolve(phi_shape, dens, p, scale)
    if scale < 1.0:
        phi = cv2.resize(phi, (x1 - x0, y1 - y0), interpolation=cv2.INTER_LINEAR) / scale
    phi_full = np.full((h_img, w_img), fill, np.float32)
    phi_full[y0:y1, x0:x1] = phi
    diag = SegmentationDiagnostics(roi, scale, steps, converged, speed, dens.sigma, dens.share,
                                   1e3 * (time.perf_counter() - t0))
    return SegmentationResult(phi_full > 0, phi_full, diag)
