"""Parameters of the two-region level-set segmentation (paper §2.2, eq. 9, and the shape term of §4).

Units: lengths in full-resolution pixels, data terms in nats (log-likelihood ratios) per pixel; the
parameters are rescaled internally when the region of interest is processed at a lower resolution.
"""

from __future__ import annotations

from dataclasses import dataclass

from .heaviside import HEAVISIDE_KINDS
from .region_density import COLOUR_SPACES


@dataclass(frozen=True)
class LevelSetParams:
    """Segmentation settings with their defaults.

    Attributes:
        median_filter: aperture of a median filter applied to the ROI image before anything else
            (3, default; 0 = off; 3 or 5 remove impulse noise such as 25 % random pixels).
        colour_space: histogram colour space, "rgb" (default), "ycrcb" or "lab".
        bins: histogram bins per channel (must divide 256); 32 -> 32³ bins of width 8.
        hist_sigma: standard deviation of the Gaussian K_σ smoothing the histograms, in bins (1.0).
        density_floor: share of the uniform density mixed into each density (0.01), bounds log p.
        max_log_ratio: |log p1/p2| is clipped to this (6 nats) so single pixels cannot dominate.
        nu: ν, weight of the contour length (curvature) term, nats per px (1.0).
        shape_weight: λ, weight of the shape term λ(Φ_shape − Φ), nats per px² (0.05): at the zero
            level a prior boundary d px away pulls with λ·d nats.
        heaviside: "erf" (paper; narrow band) or "atan".
        epsilon: Heaviside width ε in px (1.5).
        max_iterations: gradient-descent steps (80).
        em_every: re-estimate p1, p2 (and the plate noise level) every this many steps (10).
        reinit_every: reset Φ to a signed distance every this many steps (5).
        cfl: largest change of Φ per step in working-grid px (1.0); the step size adapts to it.
        tolerance: stop when the front moved less than this many working px per step on average
            over a re-initialisation period (pixels that changed region / (contour length · steps),
            0.004), checked after ``min_iterations`` (10).
        margin, margin_fraction: ROI = prior bounding box grown by max(margin px, fraction·box size)
            on each side (40 px, 0.15); the front cannot leave the ROI, so this is the capture range
            for limbs that moved out of the prior.
        max_pixels: ROIs larger than this many pixels are downscaled to it (60000) with INTER_AREA
            (30000 lost about 1 px on each side of thin limbs: IoU against truth masks 0.946 vs 0.934 on
            the no-skirt walk, 0.973 vs 0.964 on the skirt dance; ~20 ms more per view).
        plate_weight: with a background plate, initial share w of the plate component in
            p2 = w·N(plate, σ²) + (1 − w)·p_changed (0.6; then re-estimated by EM).
        plate_sigma_min: floor of the robustly estimated plate noise σ, colour units (2.0). Above the
            real noise the plate term cannot see a subject whose colour is close to the plate's: on the
            low-key synthetic takes (shaded skirt and legs about 10 units from the plate) the segmentation's
            IoU against the rendered truth masks was 0.906-0.913 with a floor of 8, 0.955-0.964 with 2,
            0.960-0.969 with 1 (skirt takes; no-skirt walk 0.888 -> 0.934); real footage's own noise
            (estimated per frame) sets σ above the floor anyway.
    """

    median_filter: int = 3
    colour_space: str = "rgb"
    bins: int = 32
    hist_sigma: float = 1.0
    density_floor: float = 0.01
    max_log_ratio: float = 6.0
    nu: float = 1.0
    shape_weight: float = 0.05
    heaviside: str = "erf"
    epsilon: float = 1.5
    max_iterations: int = 80
    min_iterations: int = 10
    em_every: int = 10
    reinit_every: int = 5
    cfl: float = 1.0
    tolerance: float = 0.004
    margin: int = 40
    margin_fraction: float = 0.15
    max_pixels: int = 60000
    plate_weight: float = 0.6
    plate_sigma_min: float = 2.0

    def __post_init__(self) -> None:
        if self.colour_space not in COLOUR_SPACES:
            raise ValueError(f"LevelSetParams.colour_space: {self.colour_space!r} not in {COLOUR_SPACES}")
        if self.heaviside not in HEAVISIDE_KINDS:
            raise ValueError(f"LevelSetParams.heaviside: {self.heaviside!r} not in {HEAVISIDE_KINDS}")
        for name in ("epsilon", "cfl", "max_log_ratio", "plate_sigma_min"):
            if not getattr(self, name) > 0:
                raise ValueError(f"LevelSetParams.{name} must be > 0, got {getattr(self, name)}")
        for name in ("nu", "shape_weight", "hist_sigma", "tolerance"):
            if getattr(self, name) < 0:
                raise ValueError(f"LevelSetParams.{name} must be >= 0, got {getattr(self, name)}")
        for name in ("density_floor", "plate_weight"):
            if not 0 <= getattr(self, name) < 1:
                raise ValueError(f"LevelSetParams.{name} must be in [0, 1), got {getattr(self, name)}")
        if self.median_filter not in (0, 3, 5):
            raise ValueError(f"LevelSetParams.median_filter must be 0, 3 or 5, got {self.median_filter}")
        for name in ("max_iterations", "em_every", "reinit_every", "max_pixels"):
            if getattr(self, name) < 1:
                raise ValueError(f"LevelSetParams.{name} must be >= 1, got {getattr(self, name)}")
