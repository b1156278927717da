"""Reconstraining after draping (paper Fig. 8): stretched edges of free particles back.

Rotations keep the distances along each column; the ring direction (column to column)
stretches.  Every edge with at least one free end that is longer than ``max_stretch * rest`` is
projected back towards its rest length (to ``target * rest``, over-relaxed by ``relaxation``),
moving only free particles (a fixed particle touches the skin and stays).  Edges are processed in
disjoint colour groups (even / odd ring edges, even / odd column edges; an odd ring count adds
the wrap-around edge as a group of its own), i.e. a vectorised Gauss-Seidel sweep, repeated
until no free edge exceeds the threshold, ``max_iterations`` sweeps, or a stall.  Column edges
take part too so that pulling a ring together does not stretch the columns.

With a collider, every sweep moves a particle at most its known distance to the body plus
``max_move`` and pushes the particles that may have entered it back out, so a pull across a limb
ends against the limb instead of passing through it.

Kinematic draping can leave fixed points too far apart for the free particles between them
(e.g. taut columns from the waistband to different contacts on a spread leg): the constraints
are then infeasible with the contacts held (:func:`contacts_too_far` detects the simple cases).
``stall_weights`` then lets the contacts move too (they slide over the skin, kept out of it);
otherwise the sweeps stall and the caller reports the remaining stretch (:func:`free_edge_stretch`).
"""

from __future__ import annotations

import numpy as np

from .collision import Collider
from .fastnp import einsum, true_indices
from .grid import edge_lengths
from .rows import RowWriter

_PUSH_BOUND = 0.03  # metres: sweeps never drag a particle deeper than this into the body


def _column_order(C: int) -> np.ndarray:
    """(C,) order in which reconstraining stores the columns: even ones, then odd ones, so that
    every colour group of ring edges is a pair of plain column ranges (fast, contiguous)."""
    return np.r_[0:C:2, 1:C:2]


def _edge_groups(R: int, C: int) -> list[tuple[tuple, tuple, str, tuple]]:
    """Colour groups of grid edges as index pairs (slices, and one index array) into (R, C, ...) arrays in
    :func:`_column_order`; no particle is in two edges of a group.  Each item: (index of end a, index of end b, 'h' or
    'v', index of the rest length in the same order)."""
    full = slice(None)
    n_even, n_odd = (C + 1) // 2, C // 2
    wrap = int(np.argsort(_column_order(C))[C - 1])  # where column C-1 is stored
    rings = [((full, slice(0, n_odd)), (full, slice(n_even, n_even + n_odd)), "h", (full, slice(0, n_odd)))]
    if C % 2 == 0:  # the wrap-around edge (C-1, 0) shares no particle with the edges (2m+1, 2m+2)
        odd = slice(n_even, 2 * n_even)
        rings.append(((full, odd), (full, np.r_[1:n_even, 0]), "h", (full, odd)))
    else:  # column C-1 is even and ends an edge (2m+1, 2m+2): the wrap-around edge on its own
        rings += [((full, slice(n_even, 2 * n_even - 1)), (full, slice(1, n_even)), "h",
                   (full, slice(n_even, 2 * n_even - 1))),
                  ((full, slice(wrap, wrap + 1)), (full, slice(0, 1)), "h", (full, slice(wrap, wrap + 1)))]
    return rings + [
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


def contacts_too_far(P: np.ndarray, fixed: np.ndarray, rest_vertical: np.ndarray,
                     rest_horizontal: np.ndarray, max_stretch: float) -> bool:
    """True when two fixed particles of a ring (cyclically) or of a column, with only free
    particles between them, are farther apart than ``max_stretch`` times the rest length of the
    chain between them: no motion of the free particles alone can then meet the threshold.

    (A necessary condition only: the grid couples rings and columns, and the body is in the way.)
    """
    R, C = fixed.shape
    i, j = np.nonzero(fixed)  # ring-major order
    if i.size < 2:
        return False
    # rings: each fixed particle and the next fixed one of its ring (wrapping to the ring's first)
    first = np.searchsorted(i, i)  # index of the first fixed particle of each one's ring
    nxt = np.arange(1, i.size + 1)
    nxt[-1] = 0
    wrap = (nxt == 0) | (i[nxt] != i)
    nxt = np.where(wrap, first, nxt)
    jn = j[nxt]
    gap = (jn - j) % C
    cum = np.concatenate([np.zeros((R, 1)), np.cumsum(rest_horizontal, axis=1)], axis=1)  # (R, C + 1)
    chain = np.where(jn > j, cum[i, jn] - cum[i, j], cum[i, C] - cum[i, j] + cum[i, jn])
    ring = (gap >= 2) & (np.linalg.norm(P[i, jn] - P[i, j], axis=-1) > max_stretch * chain)
    if ring.any():
        return True
    # columns: consecutive fixed particles of a column (no wrap)
    jc, ic = np.nonzero(fixed.T)  # column-major order
    same = jc[1:] == jc[:-1]
    a, b, col = ic[:-1][same], ic[1:][same], jc[:-1][same]
    cumv = np.concatenate([np.zeros((1, C)), np.cumsum(rest_vertical, axis=0)], axis=0)  # (R, C)
    chain = cumv[b, col] - cumv[a, col]
    return bool(np.any((b - a >= 2) & (np.linalg.norm(P[b, col] - P[a, col], axis=-1) > max_stretch * chain)))


def _check_weights(weights: np.ndarray, shape: tuple[int, int], label: str) -> np.ndarray:
    w = np.asarray(weights, dtype=np.float64)
    if w.shape != shape or np.any(w < 0):
        raise ValueError(f"reconstrain: {label} must be (R, C) = {shape} and >= 0")
    return w


def _weighted_groups(R: int, C: int, w: np.ndarray, rest_vertical: np.ndarray, rest_horizontal: np.ndarray,
                     max_stretch: float, target: float, relaxation: float) -> list[tuple]:
    """Per colour group (all arrays in :func:`_column_order`): end indices, squared threshold
    (inf where neither end moves), then flattened over the group's edges: relaxation x target length,
    1 / rest, the two ends' shares of a correction ((n, 1)) and the two ends' rows in the (R C, 3) grid."""
    groups = []
    rows = np.arange(R * C).reshape(R, C)
    for ia, ib, kind, ir in _edge_groups(R, C):
        rest = (rest_horizontal if kind == "h" else rest_vertical)[ir]
        wa, wb = w[ia], w[ib]
        wsum = wa + wb
        movable = wsum > 0
        share = np.where(movable, wsum, 1.0)
        groups.append((ia, ib, np.where(movable, (max_stretch * rest) ** 2, np.inf),
                       (relaxation * target * rest).reshape(-1), (1.0 / rest).reshape(-1),
                       (wa / share).reshape(-1, 1), (wb / share).reshape(-1, 1),
                       rows[ia].reshape(-1), rows[ib].reshape(-1)))
    return groups


_GIVE_UP_SLACK = 1.5  # projected misses smaller than this factor are not given up on (see _out_of_reach)


def _out_of_reach(worsts: list[float], window: int, max_stretch: float, left: int) -> bool:
    """True when the worst edge's stretch, shrinking at its rate over the last ``window`` sweeps, would
    still exceed ``_GIVE_UP_SLACK * max_stretch`` after the ``left`` sweeps of the budget (or does not shrink
    at all). The slack: contacts that slide slowly at first speed up (the spread legs with a frontal wind
    meet the threshold in the budget; without slack they were given up at stretch 1.21)."""
    if len(worsts) <= window or worsts[-1] <= max_stretch:
        return False
    rate = worsts[-1] / worsts[-1 - window]
    if rate >= 1.0:
        return True
    return worsts[-1] * rate ** (left / window) > _GIVE_UP_SLACK * max_stretch


def _stalled(history: list[float], window: int) -> bool:
    """True when the best value of the last ``window`` sweeps is not 1 % below the best before."""
    return len(history) > window and min(history[-window:]) > (1.0 - 1e-2) * min(history[:-window])


def reconstrain(P: np.ndarray, weights: np.ndarray, rest_vertical: np.ndarray,
                rest_horizontal: np.ndarray, max_stretch: float = 1.1,
                max_iterations: int = 100, target: float | None = None,
                collider: Collider | None = None, margin: float = 0.0,
                stall: int = 5, distance: np.ndarray | None = None,
                max_move: float | None = None,
                stall_weights: np.ndarray | None = None, relaxation: float = 1.0,
                give_up_after: int = 0, momentum: float = 0.0,
                momentum_above: float = np.inf) -> tuple[np.ndarray, int]:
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
        max_move: with a collider, how far a particle may move in one sweep beyond its known
            distance to the body (``distance``, updated as it moves), metres; default: the
            push-out depth bound minus ``margin``, so that no sweep carries a particle through the
            body's surface deeper than the push-out looks (a pull across a limb is stopped at it).
        stall_weights: optional (R, C) weights that replace ``weights`` once the worst edge or
            the summed excess has not shrunk by 1 % over ``stall`` sweeps, or after half of
            ``max_iterations`` (the sweeps then go on within the same budget); e.g. contacts
            allowed to slide. Equal to ``weights``: ignored.
        relaxation: over-relaxation factor of each projection, in (0, 2) (1 = plain
            projection onto ``target``; above 1 an edge is pulled a little shorter, which
            compression allows, and the sweeps converge faster).
        give_up_after: from this many sweeps on (0 = never), stop once the worst edge, shrinking at its
            rate over the last ``stall`` sweeps, would still exceed ``max_stretch`` by half again at the end of
            the budget (:func:`_out_of_reach`; contacts too far apart: the remaining sweeps change little).
        momentum: heavy-ball acceleration in [0, 1): while the sweep's worst edge is longer than
            ``momentum_above`` times its rest length, the movable particles also move by this fraction of their
            motion in the previous sweep (before the collider's limit and push-out, which bound the sum). Far
            from the threshold the projections then reach farther along the grid per sweep; near it (where
            the extra motion would overshoot) the sweeps are plain.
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
    order = _column_order(C)  # the sweeps run on the columns reordered, see _edge_groups
    X = np.ascontiguousarray(np.asarray(P, dtype=np.float64)[:, order])
    w = _check_weights(weights, (R, C), "weights")[:, order]
    w_stall = None if stall_weights is None else _check_weights(stall_weights, (R, C), "stall_weights")[:, order]
    rest_vertical, rest_horizontal = rest_vertical[:, order], rest_horizontal[:, order]
    if not 0 < relaxation < 2:
        raise ValueError(f"reconstrain: relaxation {relaxation} must lie in (0, 2)")
    if max_move is None:
        max_move = _PUSH_BOUND - margin
    if not 0 <= momentum < 1:
        raise ValueError(f"reconstrain: momentum {momentum} must lie in [0, 1)")
    groups = _weighted_groups(R, C, w, rest_vertical, rest_horizontal, max_stretch, target, relaxation)
    if w_stall is not None and np.array_equal(w_stall, w):  # the stall weights change nothing: no switch
        w_stall = None
    movable = (w > 0)[..., None]
    lower = np.full((R, C), -np.inf) if distance is None else np.ascontiguousarray(
        np.asarray(distance, dtype=np.float64)[:, order])
    back = np.argsort(order)
    Xf, lower_f = X.reshape(-1, 3), lower.reshape(-1)  # views (both are C-contiguous and only changed in place)
    write = RowWriter(Xf)
    push_with_distance = getattr(collider, "push_out_with_distance", None)
    sweeps = 0
    history: list[float] = []  # summed excess stretch per sweep
    worsts: list[float] = []  # largest stretch ratio per sweep
    X_last = None  # positions at the start of the previous sweep (momentum)
    for sweeps in range(1, max_iterations + 1):
        changed = False
        excess = worst = 0.0
        X0 = X.copy() if collider is not None or momentum else None  # positions at the sweep's start
        for ia, ib, limit2, goal, inv_rest, ka, kb, ra, rb in groups:
            d = X[ib] - X[ia]
            L2 = einsum("...k,...k->...", d, d)
            bad = true_indices(L2 > limit2)  # only the stretched edges move their ends
            if not bad.size:
                continue
            changed = True
            L = np.sqrt(L2.reshape(-1).take(bad))
            ratio = L * inv_rest.take(bad)
            excess += float(np.add.reduce(ratio)) - max_stretch * ratio.size  # ratio.sum() without its wrapper
            worst = max(worst, float(np.maximum.reduce(ratio)))
            f = (relaxation - goal.take(bad) / L)[:, None] * d.reshape(-1, 3).take(bad, axis=0)
            a, b = ra.take(bad), rb.take(bad)  # no particle is in two edges of a group
            write(a, Xf.take(a, axis=0) + ka.take(bad, axis=0) * f)
            write(b, Xf.take(b, axis=0) - kb.take(bad, axis=0) * f)
        if not changed:
            return X[:, back], sweeps - 1
        if momentum and X_last is not None and worst > momentum_above:
            X += momentum * ((X0 - X_last) * movable)
        X_last = X0
        if collider is not None:
            D = X - X0
            n = np.sqrt(einsum("...k,...k->...", D, D))
            reach = np.maximum(lower, 0.0) + max_move
            far = true_indices(n > reach)
            if far.size:
                nf, rf = n.reshape(-1), reach.reshape(-1)
                r_far = rf.take(far)
                write(far, X0.reshape(-1, 3).take(far, axis=0)
                      + D.reshape(-1, 3).take(far, axis=0) * (r_far / nf.take(far))[:, None])
                nf[far] = r_far
            lower -= n
            check = true_indices(lower < margin)
            if check.size:
                bound = margin + max_move + 1e-3
                if push_with_distance is not None:  # new lower bounds: the distances found
                    pushed, lower_f[check] = push_with_distance(Xf.take(check, axis=0), margin, bound)
                else:
                    pushed = collider.push_out(Xf.take(check, axis=0), margin, passes=1, upper_bound=bound)
                    lower_f[check] = margin  # pushed ones sit at the margin, the others are farther
                write(check, pushed)
        history.append(excess)
        worsts.append(worst)
        if w_stall is not None and (_stalled(worsts, stall) or _stalled(history, stall)
                                    or sweeps >= max_iterations // 2):
            # the worst edge or the summed excess no longer shrinks, or half the budget is spent:
            # switch to the stall weights
            groups = _weighted_groups(R, C, w_stall, rest_vertical, rest_horizontal, max_stretch, target,
                                      relaxation)
            movable = (w_stall > 0)[..., None]
            w_stall, history, worsts = None, [], []
        elif _stalled(history, stall):
            break  # stalled: the remaining constraints are infeasible (or nearly so)
        elif 0 < give_up_after <= sweeps and w_stall is None and _out_of_reach(
                worsts, stall, max_stretch, max_iterations - sweeps):
            break
    return X[:, back], sweeps
