"""Sampling of neighbouring start poses to escape local minima (paper §2.4).

Around the current pose, K random start poses are drawn (seeded Gaussian per parameter in the
increment parametrisation of :meth:`KinematicChain.retract`: root rotation vector rad, root
joint translation m, angles rad; clipped to the joint limits).  A caller-supplied solve
function is run from each and the result with the smallest caller-supplied error (e.g. the
silhouette mismatch of the projected mesh) is kept.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Generic, TypeVar

import numpy as np
from numpy.typing import ArrayLike

from ..kinematics.chain import KinematicChain

T = TypeVar("T")


@dataclass
class SamplingResult(Generic[T]):
    """Outcome of :func:`best_of_samples`.

    Attributes:
        best: the solve result with the smallest error.
        best_error: its error.
        best_index: its index in ``starts`` (0 is the unperturbed pose when included).
        starts: (K, P) start poses tried.
        errors: (K,) error of every result.
    """

    best: T
    best_error: float
    best_index: int
    starts: np.ndarray
    errors: np.ndarray


def perturbed_poses(chain: KinematicChain, x: ArrayLike, spreads: ArrayLike, count: int, seed: int = 0,
                    include_current: bool = True) -> np.ndarray:
    """(count, P) start poses around ``x``.

    Args:
        x: (P,) current pose.
        spreads: (P,) standard deviations per increment parameter (rad / m); 0 keeps a parameter.
        count: number of poses returned.
        seed: RNG seed (same seed, same poses).
        include_current: the first pose is ``x`` itself (clamped to the limits).
    """
    x = chain.layout.check(x, "current pose")
    spreads = chain.layout.check(spreads, "sampling spreads")
    if np.any(spreads < 0):
        raise ValueError("sampling spreads must be non-negative")
    if count < 1:
        raise ValueError(f"sampling: count must be >= 1, got {count}")
    rng = np.random.default_rng(seed)
    out = np.empty((count, x.size))
    for k in range(count):
        if k == 0 and include_current:
            out[k] = chain.clamp(x)
        else:
            out[k] = chain.clamp(chain.retract(x, rng.normal(size=x.size) * spreads))
    return out


def best_of_samples(chain: KinematicChain, x: ArrayLike, solve: Callable[[np.ndarray], T],
                    error: Callable[[T], float], spreads: ArrayLike, count: int, seed: int = 0,
                    include_current: bool = True, stop_below: float | None = None) -> SamplingResult[T]:
    """Run ``solve`` from ``count`` start poses around ``x``; keep the result of smallest ``error``.

    Non-finite errors count as worse than any finite one.  With ``stop_below`` the remaining
    starts are skipped once a result's error is below it (``starts`` / ``errors`` then hold
    only the starts tried).
    """
    starts = perturbed_poses(chain, x, spreads, count, seed, include_current)
    results: list[T] = []
    errors: list[float] = []
    for s in starts:
        results.append(solve(s))
        e = float(error(results[-1]))
        errors.append(e if np.isfinite(e) else np.inf)
        if stop_below is not None and errors[-1] < stop_below:
            break
    i = int(np.argmin(errors))
    return SamplingResult(best=results[i], best_error=float(errors[i]), best_index=i,
                          starts=starts[: len(results)], errors=np.array(errors))
