"""Reconstraining after draping (paper Fig. 8): stretched edges of free particles back to rest.

Rotations keep the distances along each column; the ring direction (column to column) stretches.
Every edge with at least one free end that is longer than ``max_stretch * rest`` is projected
back to its rest length (the minimal distance), moving only free particles (a fixed particle
touches the skin and stays).  Kinematic draping can leave fixed points too far apart for the free particles between
them (the constraints are then infeasible); the sweeps stop at ``max_iterations`` or when they stall, and the
caller reports the remaining stretch (``free_edge_stretch``).  Edges are processed in disjoint
colour groups (even / odd ring
edges, even / odd column edges), i.e. a vectorised Gauss-Seidel sweep, repeated until no free
edge exceeds the threshold or ``max_iterations`` sweeps.  Column edges take part too so that
pulling a ring together does not stretch the columns.
"""

from __future__ import annotations

import numpy as np

from .collision import Collider
from .grid import edge_lengths


_PUSH_BOUND = 0.03  # metres: a sweep never drags a particle deeper than this into the body


def _edge_groups(R: int, C: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """Colour groups of grid edges as flat index pairs (a, b); edges in a group share no particle."""
    ring = np.arange(R)[:, None] * C
    groups = []
    ks = np.arange(C)
    parity = [ks[(ks % 2 == 0) & (ks < C - C % 2)], ks[ks % 2 == 1]]
    if C % 2:
        parity.append(np.array([C - 1]))
    for k in parity:
        groups.append(((ring + k[None]).reshape(-1), (ring + ((k + 1) % C)[None]).reshape(-1)))
    for start in (0, 1):
        i = np.arange(start, R - 1, 2)[:, None]
        cols = np.arange(C)[None]
        groups.append(((i * C + cols).reshape(-1), ((i + 1) * C + cols).reshape(-1)))
    return groups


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
                stall: int = 5) -> tuple[np.ndarray, int]:
    """Pull stretched free edges of a (R, C, 3) grid back to rest length.

    Args:
        P: (R, C, 3) positions, metres.
        weights: (R, C) inverse masses: 0 for particles that do not move (fixed), 1 for free
            ones; a boolean array is read as "movable".
        rest_vertical: (R-1, C), rest_horizontal: (R, C) rest lengths (see ``edge_lengths``).
        max_stretch: threshold ratio; edges longer than ``max_stretch * rest`` are projected.
        target: ratio they are projected to (default halfway between 1 and ``max_stretch``;
            1.0 = the rest "minimal distance", which converges worse: over-projection can cycle).
        collider, margin: if given, the particles moved by a sweep are pushed out of the body
            to ``margin`` after it, so that pulling cloth together never drags it through a limb.
        stall: stop when the worst violation has not dropped by 1 % over this many sweeps.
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
    X = P.reshape(-1, 3).copy()
    w = np.asarray(weights, dtype=np.float64).reshape(-1)
    if w.size != R * C or np.any(w < 0):
        raise ValueError(f"reconstrain: weights must be (R, C) = {(R, C)} and >= 0")
    groups = _edge_groups(R, C)
    rests = []
    for a, b in groups:
        vertical = (a // C) != (b // C)
        rv = rest_vertical.reshape(-1)[np.minimum(a, (R - 1) * C - 1)]
        rh = rest_horizontal.reshape(-1)[a]
        rests.append(np.where(vertical, rv, rh))
    sweeps = 0
    history: list[float] = []
    for sweeps in range(1, max_iterations + 1):
        changed = False
        worst = 1.0
        X0 = X.copy() if collider is not None else X
        for (a, b), r in zip(groups, rests):
            d = X[b] - X[a]
            L = np.linalg.norm(d, axis=1)
            wsum = w[a] + w[b]
            bad = (L > max_stretch * r) & (wsum > 0)
            if not bad.any():
                continue
            changed = True
            worst = max(worst, float(np.max(L[bad] / r[bad])))
            a_, b_, d_, L_, ws = a[bad], b[bad], d[bad], L[bad], wsum[bad]
            corr = ((L_ - target * r[bad]) / L_ / ws)[:, None] * d_
            X[a_] += w[a_, None] * corr
            X[b_] -= w[b_, None] * corr
        if not changed:
            return X.reshape(R, C, 3), sweeps - 1
        history.append(worst)
        if len(history) > stall and worst > (1.0 - 1e-2) * history[-1 - stall]:
            break  # stalled: the remaining constraints are infeasible (or nearly so)
        if collider is not None:
            moved = np.any(X != X0, axis=1)
            X[moved] = collider.push_out(X[moved], margin, passes=1, upper_bound=margin + _PUSH_BOUND)
    return X.reshape(R, C, 3), sweeps
