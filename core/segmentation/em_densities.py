"""EM re-estimation of the object / background colour densities p1, p2 on the working grid (paper §2.2).

Without a plate, p1 and p2 are smoothed colour histograms of the pixels weighted by H(Φ) and 1 − H(Φ).
With a clean background plate, p2 is the mixture w·N(plate(x), σ² I₃) + (1 − w)·p_changed: the per-pixel
plate term explains unchanged background, the histogram p_changed (background pixels weighted by their
responsibility for the "changed" component) explains shadows and other changes; σ is the robust MAD of
image − plate over the current background and w the mean plate responsibility there.
"""

from __future__ import annotations

import numpy as np

from .params import LevelSetParams
from .region_density import (colour_bin_indices, histogram_density, plate_density, plate_residual,
                             robust_plate_sigma, to_colour_space)

_SIGMA_SUBSAMPLE = 4  # every 4th background pixel enters the plate-noise median


class RegionDensities:
    """Colour model of one view's region of interest.

    Args:
        rgb: (h, w, 3) uint8 RGB working image.
        plate: (h, w, 3) uint8 RGB background plate on the same grid, or None.
        params: bins, colour space, smoothing, floor, clipping and plate settings.
    """

    def __init__(self, rgb: np.ndarray, plate: np.ndarray | None, params: LevelSetParams) -> None:
        self.params = params
        self.shape = rgb.shape[:2]
        self.idx = colour_bin_indices(to_colour_space(rgb, params.colour_space), params.bins).ravel()
        self.plate = plate
        self._diff = plate_residual(rgb, plate) if plate is not None else None
        self._d2 = np.einsum("hwc,hwc->hw", self._diff, self._diff).ravel() if plate is not None else None
        self.sigma: float | None = None
        self.share: float | None = params.plate_weight if plate is not None else None
        self._log_p1 = np.zeros(params.bins ** 3)
        self._p_changed: np.ndarray | None = None
        self._lr_pixels: np.ndarray | None = None  # (h*w,) per-pixel log ratio with a plate
        self._lr_bins: np.ndarray | None = None    # (bins³,) per-colour log ratio without

    def update(self, w1: np.ndarray) -> None:
        """Re-estimate the densities from (h*w,) object memberships w1 = H(Φ) in [0, 1]."""
        p = self.params
        w2 = 1.0 - w1
        p1 = histogram_density(self.idx, w1, p.bins, p.hist_sigma, p.density_floor)
        if self.plate is None:
            p2 = histogram_density(self.idx, w2, p.bins, p.hist_sigma, p.density_floor)
            self._lr_bins = np.log(p1) - np.log(p2)
            return
        background = (w2 > 0.5).reshape(self.shape)
        self.sigma = robust_plate_sigma(self._diff, background, p.plate_sigma_min, _SIGMA_SUBSAMPLE)
        pp = plate_density(self._d2, self.sigma)
        if self._p_changed is None:
            self._p_changed = histogram_density(self.idx, w2, p.bins, p.hist_sigma, p.density_floor)
        share = float(self.share)
        pc = self._p_changed[self.idx]
        resp = share * pp / (share * pp + (1.0 - share) * pc + 1e-300)
        self.share = float(np.clip(np.dot(w2, resp) / max(float(w2.sum()), 1e-9), 0.02, 0.98))
        self._p_changed = histogram_density(self.idx, w2 * (1.0 - resp), p.bins, p.hist_sigma, p.density_floor)
        p2 = self.share * pp + (1.0 - self.share) * self._p_changed[self.idx]
        self._lr_pixels = np.log(p1[self.idx]) - np.log(p2)

    def log_ratio(self, pixels: np.ndarray) -> np.ndarray:
        """(n,) float32 log p1/p2 clipped to ±max_log_ratio at flat working-grid pixel indices (n,)."""
        lr = self._lr_bins[self.idx[pixels]] if self.plate is None else self._lr_pixels[pixels]
        m = self.params.max_log_ratio
        return np.clip(lr, -m, m).astype(np.float32)
