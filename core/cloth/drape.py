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
        iterations: draping iterations performed that moved something.
        layout: cache of (fixed mask, Segments) kept by :func:`current_segments`.
    """

    P: np.ndarray
    fixed: np.ndarray
    pinned: np.ndarray
    sd: np.ndarray
    exact: np.ndarray | None = None
    iterations: int = 0
    layout: tuple | None = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.exact is None:
            self.exact = np.ones(self.fixed.shape, dtype=bool)

    def copy(self) -> "DrapeState":
        return DrapeState(self.P.copy(), self.fixed.copy(), self.pinned.copy(), self.sd.copy(),
                          self.exact.copy(), self.iterations)


def _rotations(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """(S, 3, 3) rotations about unit axes (S, 3) by angles (S,) radians (Rodrigues).

    Same matrices as ``kinematics.twist.exp_so3(axis * angle)``, specialised to unit axes (no
    normalisation, no small-angle series): this runs in every draping iteration.
    """
    c, s = np.cos(angle), np.sin(angle)
    x, y, z = axis[:, 0] * s, axis[:, 1] * s, axis[:, 2] * s
    Rm = ((1.0 - c)[:, None, None] * axis[:, :, None]) * axis[:, None, :]
    # c I + [axis]_x sin, added in one operation (a + (-b) is exactly a - b)
    Rm += np.stack([c, -z, y, z, c, -x, -y, x, c], axis=1).reshape(-1, 3, 3)
    return Rm


def _rotate_about(rel: np.ndarray, rotations: np.ndarray) -> np.ndarray:
    """(n, 3) vectors ``rel`` rotated by (n, 3, 3) matrices."""
    return np.einsum("nij,nj->ni", rotations, rel)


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
    if not sel.any():
        return touched, touch
    everyone = bool(sel.all())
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
    sd_c = sd_cur - np.sqrt(np.einsum("ij,ij->i", move, move))
    near = sd_c < params.threshold
    if near.any():
        sd_c[near] = collider.signed_distance(cand[near], upper_bound=params.query_bound)
    exact_c = near & (sd_c < params.query_bound)
    contact = near & (sd_c < params.threshold)
    if contact.any():
        stale = contact & ~exf.take(f)
        if stale.any():  # the secant needs the true distance where the particle is now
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
        if part.any():
            sp = s[part]
            cand[part] = pivot[part] + _rotate_about(rel[part], _rotations(axis, angle * alpha).take(sp, axis=0))
            move = cand[part] - old[part]
            cur = sd_cur[part]
            sd_c[part] = np.where(near[part], cur + a[part] * (sd_c[part] - cur),
                                  cur - np.sqrt(np.einsum("ij,ij->i", move, move)))
            exact_c &= ~part
    scatter_rows(Pf, f, cand)
    sdf[f] = sd_c
    exf[f] = exact_c
    return touched, touch


def swing_axes(seg: Segments, step: float, up: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Fig. 6 joint of every segment: (S, 3) unit axes and (S,) angles (0 for segments at rest)."""
    d = seg.far - seg.pivot
    du = d @ up
    dh = d - du[:, None] * up  # projected onto the pivot's horizontal plane
    hn = np.sqrt(np.einsum("ij,ij->i", dh, dh))
    phi = np.arctan2(hn, -du)  # angle from the pivot's downward vertical, [0, pi]
    rest = (hn < _EPS) | ~seg.valid
    # up x (dh / |dh|): the horizontal direction turned by 90 degrees about up
    axis = (dh @ _cross_matrix_t(up)) / np.where(rest, 1.0, hn)[:, None]
    angle = np.where(rest, 0.0, np.minimum(step, phi))
    return axis, angle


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
    if cached is not None and not cached[1].loose and (cached[0] == state.fixed).all():
        return cached[1].refreshed(state.P)
    seg = find_segments(state.fixed, state.P)
    state.layout = (state.fixed.copy(), seg)
    return seg


def kinematic_step(state: DrapeState, collider: Collider, params: DrapeParams) -> bool:
    """One draping iteration in place; returns False when nothing moved (all fixed or at rest)."""
    seg = current_segments(state)
    axis, angle = swing_axes(seg, params.step, params.up)
    if not (angle > 0).any():
        return False
    _, touch = rotate_with_contact(state, seg, axis, angle, collider, params)
    state.fixed |= touch
    state.iterations += 1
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
    for _ in range(params.iterations):
        if not kinematic_step(state, collider, params):
            break
    return state
