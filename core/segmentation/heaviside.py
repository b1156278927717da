"""Regularised Heaviside functions H(s) and their derivatives H'(s) (paper §2.2).

``s`` is a level-set value in pixels (signed distance, positive inside the object); ``epsilon`` is the
width of the smoothing in pixels.

- ``"erf"`` (the paper's choice): H(s) = ½(1 + erf(s / (ε√2))), H'(s) = N(s; 0, ε²). H' is practically
  zero beyond 3ε, so Φ only evolves in a narrow band around its zero level (local, tracking-friendly).
- ``"atan"`` (Chan–Vese): H(s) = ½ + atan(s / ε) / π, H'(s) = ε / (π (ε² + s²)). Heavy tails: far pixels
  can still change region, so new components may appear away from the contour.
"""

from __future__ import annotations

import numpy as np
from scipy.special import erf

HEAVISIDE_KINDS = ("erf", "atan")


def _check(kind: str, epsilon: float) -> None:
    if kind not in HEAVISIDE_KINDS:
        raise ValueError(f"heaviside: unknown kind {kind!r}; expected one of {HEAVISIDE_KINDS}")
    if not epsilon > 0:
        raise ValueError(f"heaviside: epsilon must be > 0 px, got {epsilon}")


def heaviside(s: np.ndarray, epsilon: float, kind: str = "erf") -> np.ndarray:
    """Smoothed step H(s) in [0, 1] of level-set values ``s`` (any shape, px); same shape and dtype class."""
    _check(kind, epsilon)
    s = np.asarray(s)
    if kind == "erf":
        return 0.5 * (1.0 + erf(s / (epsilon * np.sqrt(2.0))))
    return 0.5 + np.arctan(s / epsilon) / np.pi


def heaviside_derivative(s: np.ndarray, epsilon: float, kind: str = "erf") -> np.ndarray:
    """H'(s) (1/px) of level-set values ``s`` (any shape, px); integrates to 1 over s."""
    _check(kind, epsilon)
    s = np.asarray(s)
    if kind == "erf":
        return np.exp(-0.5 * (s / epsilon) ** 2) / (epsilon * np.sqrt(2.0 * np.pi))
    return epsilon / (np.pi * (epsilon * epsilon + s * s))
