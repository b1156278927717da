"""Reconstraining after draping (paper Fig. 8): stretched edges of free particles back.

Rotations keep the distances along each column; the ring direction (column to column)
stretches.  Every edge with at least one free end that is longer than ``max_stretch * rest`` is
projected back towards its rest length (to ``target * rest``), moving only free particles (a
fixed particle touches the skin and stays).  Edges are processed in disjoint colour groups (even
/ odd / wrap-around ring edges, even / odd column edges), i.e. a vectorised Gauss-Seidel sweep,
repeated until no free edge exceeds the threshold, ``max_iterations`` sweeps, or a stall.
Column edges take part too so that pulling a ring together does not stretch the columns.

Kinematic draping can leave fixed points too far apart for the free particles between them
(e.g. taut columns from the waistband to different contacts on a spread leg): the constraints
are then infeasible, the sweeps stall and the caller reports the remaining stretch
(:func:`free_edge_stretch`).
"""

from __future__ import annotations

import numpy as np

from .collision import Collider
from .grid import edge_lengths

_PUSH_BOUND = 0.03  # metres: sweeps never drag a particle deeper than this into the body


def _edge_groups(R: int, C: int) -> list[tuple[tuple, tuple, str, tuple]]:
    """Colour groups of grid edges as slice pairs into (R, C, ...) arrays; no particle is in two
    edges of a group.  Each item: (index of end a, index of end b, 'h' or 'v', index of the rest)."""
    full = slice(None)
    last = C - C % 2  # even pairs (0, 1), (2, 3), ... below this column
    return [
        ((full, slice(0, last, 2)), (full, slice(1, last, 2)), "h", (full, slice(0, last, 2))),
        ((full, slice(1, C - 1, 2)), (full, slice(2, C, 2)), "h", (full, slice(1, C - 1, 2))),
        ((full, slice(C - 1, C)), (full, slice(0, 1)), "h", (full, slice(C - 1, C))),  # wrap
        ((slice(0, R - 1, 2),), (slice(1, R, 2),), "v", (slice(0, R - 1, 2),)),
        ((slice(1, R - 1, 2),), (slice(2, R, 2),), "v", (slice(1, R - 1, 2),)),
    ]


def free_edge_stretch(P: np.ndarray, fixed: np.ndarray, rest_vertical: np.ndarray,
                      rest_horizontal: np.ndarray) -> float:
    """Largest length / rest ratio over edges with at least one free end (1.0 if none), (R, C, 3) grid."""
    v, h = edge_lengths(P)
    free = ~fixed
    fv = free[1:] | free[:-1]
    fh = free | np.roll(free, -1, axis=1)
    ratios = np.concatenate([(v / rest_vertical)[fv], (h / rest_horizontal)[fh]])
    return float(ratios.max()) if ratios.size else 1.0


def reconstrain(P: np.ndarray, weights: np.ndarray, rest_vertical: np.ndarray,
                rest_horizontal: np.ndarray, max_stretch: float = 1.1,
                max_iterations: int = 100, target: float | None = None,
                collider: Collider | None = None, margin: float = 0.0,
                stall: int = 5, distance: np.ndarray | None = None) -> tuple[np.ndarray, int]:
    """Pull stretched free edges of a (R, C, 3) grid back to rest length.

    Args:
        P: (R, C, 3) positions, metres.
        weights: (R, C) inverse masses: 0 for particles that do not move (fixed), 1 for free
            ones; a boolean array is read as "movable".
        rest_vertical: (R-1, C), rest_horizontal: (R, C) rest lengths (see ``edge_lengths``).
        max_stretch: threshold ratio; edges longer than ``max_stretch * rest`` are projected.
        target: ratio they are projected to (default halfway between 1 and ``max_stretch``;
            1.0 = the rest "minimal distance", which converges worse: over-projection can cycle).
        collider, margin: if given, the particles moved are pushed out of the body to ``margin``
            after every sweep, so that pulling cloth together never drags it through a limb (the
            caller pushes out once more at the end).
        distance: optional (R, C) lower bounds of the particles' signed distances at P; a
            particle whose bound minus its motion stays above ``margin`` is not queried.
        stall: stop when the summed excess stretch of the violated edges has not dropped by 1 %
            over this many sweeps.
    Returns:
        new (R, C, 3) positions and the number of sweeps done.
    """
    R, C, _ = P.shape
    if rest_vertical.shape != (R - 1, C) or rest_horizontal.shape != (R, C):
        raise ValueError(f"reconstrain: rest lengths {rest_vertical.shape}, {rest_horizontal.shape} "
                         f"do not match the grid {(R, C)}")
    if target is None:
        target = 1.0 + 0.5 * (max_stretch - 1.0)
    if not 1.0 <= target <= max_stretch:
        raise ValueError(f"reconstrain: target {target} must lie in [1, max_stretch={max_stretch}]")
    X = np.array(P, dtype=np.float64)
    w = np.asarray(weights, dtype=np.float64)
    if w.shape != (R, C) or np.any(w < 0):
        raise ValueError(f"reconstrain: weights must be (R, C) = {(R, C)} and >= 0")
    groups = []
    for ia, ib, kind, ir in _edge_groups(R, C):
        rest = (rest_horizontal if kind == "h" else rest_vertical)[ir]
        wa, wb = w[ia], w[ib]
        wsum = wa + wb
        groups.append((ia, ib, rest, wa[..., None], wb[..., None], wsum > 0, np.where(wsum > 0, wsum, 1.0)))
    lower = np.full((R, C), -np.inf) if distance is None else np.array(distance, dtype=np.float64)
    sweeps = 0
    history: list[float] = []
    for sweeps in range(1, max_iterations + 1):
        changed = False
        excess = 0.0
        if collider is not None:
            X0 = X.copy()
        for ia, ib, rest, wa, wb, movable, wsum in groups:
            A, B = X[ia], X[ib]  # views into X
            d = B - A
            L = np.sqrt(np.einsum("...k,...k->...", d, d))
            bad = (L > max_stretch * rest) & movable
            if not bad.any():
                continue
            changed = True
            excess += float(np.sum(L[bad] / rest[bad] - max_stretch))
            f = np.where(bad, (L - target * rest) / (np.where(bad, L, 1.0) * wsum), 0.0)[..., None] * d
            A += wa * f
            B -= wb * f
        if not changed:
            return X, sweeps - 1
        history.append(excess)
        if len(history) > stall and excess > (1.0 - 1e-2) * history[-1 - stall]:
            break  # stalled: the remaining constraints are infeasible (or nearly so)
        if collider is not None:
            lower -= np.linalg.norm(X - X0, axis=-1)
            check = np.any(X != X0, axis=-1) & (lower < margin)
            if check.any():
                before = X[check]
                X[check] = collider.push_out(before, margin, passes=1, upper_bound=margin + _PUSH_BOUND)
                lower[check] = margin  # pushed ones sit at the margin, the others are farther
    return X, sweeps
