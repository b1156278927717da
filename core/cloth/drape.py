"""Kinematic cloth draping (paper §3, Figs. 5-6), vectorised over particles.

Per iteration every segment (see :mod:`.segments`) rotates rigidly about its pivot (the nearest
fixed point) by the paper's joint: the direction pivot -> particle (the segment's far end) is
projected onto the pivot's horizontal plane and turned by 90 degrees in it, giving the axis
``n = up x d_h / |d_h|``; a positive rotation about ``n`` lowers the particle.  When a particle
passes below the pivot's vertical, ``d_h`` flips and so does the axis: the particle swings back.
The step is ``min(step, angle to the pivot's downward vertical)`` so that a swinging particle
comes to rest hanging exactly below its pivot instead of oscillating by +-2 degrees forever.

Contacts: the candidate positions of the moving particles are queried once per iteration (only
those whose last distance minus their motion might fall below ``threshold``); in a
segment whose candidate comes closer than ``threshold`` to the body, the particle nearest the
pivot along the chain becomes a fixed point, and the segment turns only the largest fraction of
the step that keeps every particle of it above ``threshold / 2`` (secant on the two signed
distances of each particle).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

from .collision import Collider
from .fastnp import all_true, any_true, count, einsum, true_indices
from .params import DrapeParams
from .rows import scatter_rows
from .segments import Segments, find_segments

_EPS = 1e-12


@dataclass
class DrapeState:
    """Cloth state during draping.

    Attributes:
        P: (R, C, 3) world positions, metres.
        fixed: (R, C) fixed points (touching the body, or pinned).
        pinned: (R, C) particles pinned by the caller (the waistband); never moved.
        sd: (R, C) signed distance of each particle to the body, metres: exact where ``exact``,
            else a lower bound.
        exact: (R, C) None or mask of particles whose ``sd`` is exact (None = all).
        iterations: draping iterations performed that moved something (the most any segment has done).
        layout: cache of (fixed mask, Segments) kept by :func:`current_segments`.
        steps: None or (2 C,) iterations each segment id has moved in (see :func:`kinematic_pass`).
        touched_last: None or (2 C,) segments that touched the body in :func:`kinematic_pass`'s last iteration.
    """

    P: np.ndarray
    fixed: np.ndarray
    pinned: np.ndarray
    sd: np.ndarray
    exact: np.ndarray | None = None
    iterations: int = 0
    layout: tuple | None = field(default=None, repr=False, compare=False)
    steps: np.ndarray | None = field(default=None, repr=False, compare=False)
    touched_last: np.ndarray | None = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.exact is None:
            self.exact = np.ones(self.fixed.shape, dtype=bool)

    def copy(self) -> "DrapeState":
        return DrapeState(self.P.copy(), self.fixed.copy(), self.pinned.copy(), self.sd.copy(),
                          self.exact.copy(), self.iterations,
                          steps=None if self.steps is None else self.steps.copy())

    def segment_steps(self) -> np.ndarray:
        """(2 C,) iterations each segment id (tail c, head C + c) has moved in, kept in place."""
        if self.steps is None:
            self.steps = np.zeros(2 * self.fixed.shape[1], dtype=np.int64)
        return self.steps


def _rotations(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """(S, 3, 3) rotations about unit axes (S, 3) by angles (S,) radians (Rodrigues).

    Same matrices as ``kinematics.twist.exp_so3(axis * angle)``, specialised to unit axes (no
    normalisation, no small-angle series): this runs in every draping iteration.
    """
    c, s = np.cos(angle), np.sin(angle)
    x, y, z = axis[:, 0] * s, axis[:, 1] * s, axis[:, 2] * s
    Rm = ((1.0 - c)[:, None, None] * axis[:, :, None]) * axis[:, None, :]
    # c I + [axis]_x sin, added in one operation (a + (-b) is exactly a - b)
    Rm += np.array([c, -z, y, z, c, -x, -y, x, c]).T.reshape(-1, 3, 3)
    return Rm


def _rotate_about(rel: np.ndarray, rotations: np.ndarray) -> np.ndarray:
    """(n, 3) vectors ``rel`` rotated by (n, 3, 3) matrices."""
    return einsum("nij,nj->ni", rotations, rel)


def flat_views(state: DrapeState) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(R C, 3) positions, (R C,) distances and (R C,) exact flags of ``state`` as views (the state's
    arrays are made C-contiguous first, so that writes through the views reach the state)."""
    for name in ("P", "sd", "exact"):
        a = getattr(state, name)
        if not a.flags.c_contiguous:
            setattr(state, name, np.ascontiguousarray(a))
    return state.P.reshape(-1, 3), state.sd.reshape(-1), state.exact.reshape(-1)


def rotate_with_contact(state: DrapeState, seg: Segments, axis: np.ndarray, angle: np.ndarray,
                        collider: Collider, params: DrapeParams) -> tuple[np.ndarray, np.ndarray]:
    """Rotate the segments by ``angle`` (S,) about ``axis`` (S, 3), stopping at the body.

    Updates ``state.P`` and ``state.sd`` in place.  Returns a (S,) mask of the segments that
    touched and a (R, C) mask of the particle of each that touched (nearest its pivot).
    """
    S = angle.shape[0]
    touched = np.zeros(S, dtype=bool)
    touch = np.zeros(state.fixed.shape, dtype=bool)
    flat_all, s_all, key_all = seg.members()
    sel = (seg.valid & (angle != 0)).take(s_all)
    if not any_true(sel):
        return touched, touch
    everyone = all_true(sel)
    f, s = (flat_all, s_all) if everyone else (flat_all[sel], s_all[sel])
    Pf, sdf, exf = flat_views(state)
    old = Pf.take(f, axis=0)
    pivot = seg.pivot.take(s, axis=0)
    rel = old - pivot
    cand = pivot + _rotate_about(rel, _rotations(axis, angle).take(s, axis=0))
    sd_cur = sdf.take(f)
    # a particle moving by d from signed distance >= sd stays at >= sd - d: query only the
    # particles that might come within the threshold, keep a lower bound for the others
    move = cand - old
    sd_c = sd_cur - np.sqrt(einsum("ij,ij->i", move, move))
    near = sd_c < params.threshold
    if any_true(near):
        sd_c[near] = collider.signed_distance(cand[near], upper_bound=params.query_bound)
    exact_c = near & (sd_c < params.query_bound)
    contact = near & (sd_c < params.threshold)
    if any_true(contact):
        stale = contact & ~exf.take(f)
        if any_true(stale):  # the secant needs the true distance where the particle is now
            sd_cur[stale] = collider.signed_distance(old[stale])
        key = np.where(contact, key_all if everyone else key_all[sel], np.inf)
        best = np.full(S, np.inf)
        np.minimum.at(best, s, key)
        first = contact & (key == best.take(s))
        # largest fraction of the step keeping every contacting particle above threshold / 2
        # (signed distance interpolated linearly along the arc)
        num = sd_cur[contact] - 0.5 * params.threshold
        den = sd_cur[contact] - sd_c[contact]
        a_p = np.clip(np.where(den > _EPS, num / np.maximum(den, _EPS), 0.0), 0.0, 1.0)
        alpha = np.ones(S)
        np.minimum.at(alpha, s[contact], a_p)
        touched[s[first]] = True
        touch.reshape(-1)[f[first]] = True
        a = alpha.take(s)
        part = a < 1.0
        if any_true(part):
            sp = s[part]
            cand[part] = pivot[part] + _rotate_about(rel[part], _rotations(axis, angle * alpha).take(sp, axis=0))
            move = cand[part] - old[part]
            cur = sd_cur[part]
            sd_c[part] = np.where(near[part], cur + a[part] * (sd_c[part] - cur),
                                  cur - np.sqrt(einsum("ij,ij->i", move, move)))
            exact_c &= ~part
    scatter_rows(Pf, f, cand)
    sdf[f] = sd_c
    exf[f] = exact_c
    return touched, touch


def swing_axes(seg: Segments, step: float, up: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Fig. 6 joint of every segment: (S, 3) unit axes and (S,) angles (0 for segments at rest)."""
    axis, phi, rest = _swing(seg, up)
    return axis, np.where(rest, 0.0, np.minimum(step, phi))


def _swing(seg: Segments, up: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(S, 3) unit swing axes, (S,) angles from the pivot's downward vertical (radians, [0, pi]) and the
    (S,) mask of segments at rest (hanging straight down, or unused)."""
    d = seg.far - seg.pivot
    du = d @ up
    dh = d - du[:, None] * up  # projected onto the pivot's horizontal plane
    hn = np.sqrt(einsum("ij,ij->i", dh, dh))
    phi = np.arctan2(hn, -du)
    rest = (hn < _EPS) | ~seg.valid
    # up x (dh / |dh|): the horizontal direction turned by 90 degrees about up
    axis = (dh @ _cross_matrix_t(up)) / np.where(rest, 1.0, hn)[:, None]
    return axis, phi, rest


def _cross_matrix_t(u: np.ndarray) -> np.ndarray:
    """(3, 3) transpose of the matrix K with ``K @ v == u x v`` (cached: one per up vector)."""
    return _cross_matrix_t_of(tuple(float(x) for x in u))


@functools.lru_cache(maxsize=8)
def _cross_matrix_t_of(u: tuple[float, float, float]) -> np.ndarray:
    K = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]]).T
    K.setflags(write=False)
    return K


def current_segments(state: DrapeState) -> Segments:
    """Segments of the state, re-using the layout of the previous call while the fixed mask is
    unchanged (pivots are fixed particles and do not move; far ends are re-read)."""
    cached = state.layout
    if cached is not None and not cached[1].loose and all_true(cached[0] == state.fixed):
        return cached[1].refreshed(state.P)
    seg = find_segments(state.fixed, state.P)
    state.layout = (state.fixed.copy(), seg)
    return seg


def kinematic_step(state: DrapeState, collider: Collider, params: DrapeParams) -> bool:
    """One draping iteration in place (every segment at once, the paper's loop); returns False when
    nothing moved (all fixed or at rest)."""
    seg = current_segments(state)
    axis, angle = swing_axes(seg, params.step, params.up)
    moving = angle > 0
    if not any_true(moving):
        return False
    _, touch = rotate_with_contact(state, seg, axis, angle, collider, params)
    state.fixed |= touch
    state.iterations += 1
    state.segment_steps()[moving] = state.iterations
    return True


_AHEAD_POINTS = 320  # candidate positions one look-ahead query may test
_AHEAD_STEPS = 16  # iterations one look-ahead may take


def kinematic_pass(state: DrapeState, collider: Collider, params: DrapeParams) -> bool:
    """Draping iterations in place until the next contact: what ``kinematic_step`` repeated gives, faster.

    Each column of a grid hangs from its own fixed points (unless a column has none), so its segments
    swing on their own: a segment with no contact in its next k iterations turns about the same axis by
    ``min(k step, angle to the vertical)``. When few particles still move, one distance query tests the
    next iterations of every moving segment at once (:func:`_look_ahead`), each segment is carried to the
    iteration before its first contact, and one ordinary iteration follows. Every segment keeps its own
    iteration count (``state.steps``, at most ``params.iterations``); ``state.iterations`` is the largest.
    The same draping as the paper's loop up to rounding (a turn by k steps at once instead of k turns).
    Returns False when nothing moved.
    """
    seg = current_segments(state)
    steps = state.segment_steps()
    if seg.loose:  # pivots of loose columns depend on the whole grid: the iterations stay in step
        return state.iterations < params.iterations and kinematic_step(state, collider, params)
    axis, phi, rest = _swing(seg, params.up)
    live = ~rest & (steps < params.iterations)
    if not any_true(live):
        return False
    # segments that all touched in the last iteration roll along the body: the next one touches again
    rolling = state.touched_last is not None and all_true(state.touched_last[live])
    if not rolling and _look_ahead(state, seg, axis, phi, live, collider, params):
        seg = seg.refreshed(state.P)
        axis, phi, rest = _swing(seg, params.up)
        live = ~rest & (steps < params.iterations)
    angle = np.where(live, np.minimum(params.step, phi), 0.0)
    moving = angle > 0
    if any_true(moving):
        state.touched_last, touch = rotate_with_contact(state, seg, axis, angle, collider, params)
        state.fixed |= touch
        steps[moving] += 1
    state.iterations = int(np.maximum.reduce(steps))
    return True


def _look_ahead(state: DrapeState, seg: Segments, axis: np.ndarray, phi: np.ndarray, live: np.ndarray,
                collider: Collider, params: DrapeParams) -> bool:
    """Carry every live segment through its iterations before the first that touches the body (at most
    ``_AHEAD_STEPS``, leaving one of its budget), in place; False (nothing done) while more than half of
    ``_AHEAD_POINTS`` particles move (the first iterations, where most segments touch at once)."""
    flat_all, s_all, _ = seg.members()
    sel = live.take(s_all)
    n = count(sel)
    if not n or 2 * n > _AHEAD_POINTS:
        return False
    K = min(_AHEAD_STEPS, _AHEAD_POINTS // n)
    ids = true_indices(live)
    lut = np.zeros(live.shape[0], dtype=np.int64)
    lut[ids] = np.arange(ids.size)
    f, s = flat_all[sel], lut.take(s_all[sel])
    theta = np.minimum(np.arange(1, K + 1) * params.step, phi.take(ids)[:, None])  # (L, K) turn after k iterations
    Rk = _rotations(np.repeat(axis.take(ids, axis=0), K, axis=0), theta.reshape(-1)).reshape(ids.size, K, 3, 3)
    Pf, sdf, exf = flat_views(state)
    old = Pf.take(f, axis=0)
    pivot = seg.pivot.take(ids, axis=0).take(s, axis=0)
    cand = pivot[:, None, :] + einsum("nkij,nj->nki", Rk.take(s, axis=0), old - pivot)  # (n, K, 3)
    # lower bounds as the iterations would chain them (each step's chord off the last distance known)
    move = np.diff(cand, axis=1, prepend=old[:, None, :])
    sd = sdf.take(f)[:, None] - np.cumsum(np.sqrt(einsum("nkj,nkj->nk", move, move)), axis=1)
    near = sd < params.threshold
    if any_true(near):
        sd[near] = collider.signed_distance(cand[near], upper_bound=params.query_bound)
    contact = near & (sd < params.threshold)
    free = np.full(ids.size, K)  # iterations of each segment before its first contact
    np.minimum.at(free, s, np.where(contact.any(axis=1), np.argmax(contact, axis=1), K))
    rest_after = np.ceil(phi.take(ids) / params.step).astype(np.int64)  # it hangs straight down after these
    steps = state.segment_steps()
    k = np.minimum(np.minimum(free, rest_after), params.iterations - 1 - steps.take(ids))
    if not any_true(k > 0):
        return False
    kp = k.take(s)
    go = true_indices(kp > 0)
    last = kp.take(go) - 1
    rows = f.take(go)
    scatter_rows(Pf, rows, cand[go, last])
    sdf[rows] = sd[go, last]
    exf[rows] = near[go, last] & (sd[go, last] < params.query_bound)
    steps[ids] += k
    return True


def lower_until_contact(P: np.ndarray, collider: Collider, params: DrapeParams,
                        max_steps: int = 200) -> tuple[np.ndarray, np.ndarray]:
    """Translate a cloth with no fixed point along -up until it is within ``threshold``.

    Sphere tracing: each step lowers by the smallest signed distance minus ``threshold / 2``,
    which cannot cross the body.  Returns the new (R, C, 3) positions and (R, C) signed distances.
    """
    P = P.copy()
    sd = collider.signed_distance(P.reshape(-1, 3)).reshape(P.shape[:2])
    for _ in range(max_steps):
        if sd.min() < params.threshold:
            return P, sd
        P -= (sd.min() - 0.5 * params.threshold) * params.up
        sd = collider.signed_distance(P.reshape(-1, 3)).reshape(P.shape[:2])
    raise ValueError(f"lower_until_contact: the cloth did not reach the body within {max_steps} "
                     f"steps (closest distance {sd.min():.3f} m); is the body below it?")


def start_state(P: np.ndarray, pinned: np.ndarray, collider: Collider, params: DrapeParams,
                sd: np.ndarray | None = None) -> DrapeState:
    """Initial state: particles within ``threshold`` (or pinned) are fixed; an unpinned cloth
    with no contact is first lowered onto the body."""
    P = np.array(P, dtype=np.float64)
    if P.ndim != 3 or P.shape[2] != 3:
        raise ValueError(f"drape: positions must be (rings, columns, 3), got {P.shape}")
    pinned = np.asarray(pinned, dtype=bool)
    if pinned.shape != P.shape[:2]:
        raise ValueError(f"drape: pinned mask {pinned.shape} does not match the grid {P.shape[:2]}")
    if sd is None:
        sd = collider.signed_distance(P.reshape(-1, 3)).reshape(P.shape[:2])
    fixed = pinned | (sd < params.threshold)
    if not fixed.any():
        P, sd = lower_until_contact(P, collider, params)
        fixed = sd < params.threshold
    return DrapeState(P, fixed, pinned.copy(), np.asarray(sd, dtype=np.float64).copy())


def drape_grid(P: np.ndarray, pinned: np.ndarray, collider: Collider,
               params: DrapeParams | None = None) -> DrapeState:
    """Kinematic draping of a (R, C, 3) grid on a collider for ``params.iterations`` iterations
    (stops early when every particle is fixed or at rest).  No reconstraining here."""
    params = params or DrapeParams()
    state = start_state(P, pinned, collider, params)
    while kinematic_pass(state, collider, params):
        pass
    return state
