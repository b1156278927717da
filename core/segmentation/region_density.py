"""Colour densities of the two level-set regions (paper §2.2) and a background-plate likelihood.

Densities are per unit colour volume of the 8-bit colour cube (so histogram and plate densities can be
mixed): a 3-D histogram with ``bins`` bins per channel (bin width 256 / bins), smoothed with a Gaussian
K_σ of ``sigma_bins`` bins, normalised to integrate to one, mixed with a ``floor`` share of the uniform
density 1 / 256³ so no colour has zero probability.
"""

from __future__ import annotations

import cv2
import numpy as np

COLOUR_SPACES = ("rgb", "ycrcb", "lab")
_UNIFORM = 1.0 / 256.0 ** 3


def to_colour_space(image: np.ndarray, space: str) -> np.ndarray:
    """(H, W, 3) uint8 RGB -> (H, W, 3) uint8 in ``space`` ("rgb", "ycrcb" or "lab", OpenCV 8-bit scaling)."""
    if space == "rgb":
        return image
    if space == "ycrcb":
        return cv2.cvtColor(image, cv2.COLOR_RGB2YCrCb)
    if space == "lab":
        return cv2.cvtColor(image, cv2.COLOR_RGB2Lab)
    raise ValueError(f"colour space {space!r} unknown; expected one of {COLOUR_SPACES}")


def colour_bin_indices(image: np.ndarray, bins: int) -> np.ndarray:
    """(H, W, 3) uint8 -> (H, W) int32 flat 3-D histogram bin index in [0, bins³)."""
    if bins < 2 or bins > 256 or 256 % bins:
        raise ValueError(f"histogram bins per channel must divide 256 (2..256), got {bins}")
    q = (image.astype(np.int32) * bins) >> 8
    return (q[..., 0] * bins + q[..., 1]) * bins + q[..., 2]


def histogram_density(indices: np.ndarray, weights: np.ndarray, bins: int, sigma_bins: float,
                      floor: float) -> np.ndarray:
    """Smoothed, weighted colour histogram as a density.

    Args:
        indices: (N,) int bin indices from ``colour_bin_indices``.
        weights: (N,) float >= 0 membership of each pixel in the region (e.g. H(Φ)).
    Returns:
        (bins³,) density per unit colour volume (integrates to 1 over the 256³ cube).
    """
    hist = np.bincount(indices.ravel(), weights.ravel(), minlength=bins ** 3).reshape(bins, bins, bins)
    if sigma_bins > 0:
        hist = smooth_histogram(hist, sigma_bins)
    total = hist.sum()
    bin_volume = (256.0 / bins) ** 3
    if total <= 0:
        return np.full(bins ** 3, _UNIFORM)
    return (1.0 - floor) * hist.ravel() / (total * bin_volume) + floor * _UNIFORM


def smooth_histogram(hist: np.ndarray, sigma_bins: float) -> np.ndarray:
    """Separable Gaussian K_σ (σ in bins, truncated at 2.5σ, zero outside the cube) of a (b, b, b) histogram."""
    b = hist.shape[0]
    k = cv2.getGaussianKernel(2 * int(np.ceil(2.5 * sigma_bins)) + 1, sigma_bins)
    border = cv2.BORDER_CONSTANT
    a = cv2.filter2D(hist.reshape(b, b * b), -1, k, borderType=border)            # axis 0
    a = cv2.filter2D(a.reshape(b * b, b), -1, k.T, borderType=border)             # axis 2
    a = np.ascontiguousarray(a.reshape(b, b, b).transpose(0, 2, 1))
    a = cv2.filter2D(a.reshape(b * b, b), -1, k.T, borderType=border)             # axis 1
    return a.reshape(b, b, b).transpose(0, 2, 1)


def plate_residual(image: np.ndarray, plate: np.ndarray) -> np.ndarray:
    """(H, W, 3) float32 image − plate of two (H, W, 3) uint8 RGB images (colour units)."""
    return image.astype(np.float32) - plate.astype(np.float32)


def robust_plate_sigma(difference: np.ndarray, background: np.ndarray, sigma_min: float,
                       subsample: int = 1) -> float:
    """Per-channel noise level (colour units) of an (H, W, 3) image − plate difference.

    1.4826 · median |difference| (MAD of a zero-mean residual) over every ``subsample``-th pixel of the
    (H, W) bool ``background``, floored at ``sigma_min``.
    """
    if not background.any():
        return float(sigma_min)
    sel = np.flatnonzero(background.ravel())[::subsample]
    d = difference.reshape(-1, 3)[sel]
    return float(max(1.4826 * np.median(np.abs(d)), sigma_min))


def plate_density(squared_difference: np.ndarray, sigma: float) -> np.ndarray:
    """Density per unit colour volume under N(plate, σ² I₃) of pixels with |image − plate|² (any shape)."""
    return np.exp(-0.5 * squared_difference / (sigma * sigma)) / (2.0 * np.pi * sigma * sigma) ** 1.5
