"""Drape a skirt grid on a posed body (paper §3, Figs. 7-9).

Pipeline of :func:`drape_skirt`:
  1. place the grid with the pelvis (ring 0, the waistband, is pinned and never moves);
  2. lift (not in the paper): columns whose rest shape cuts into the posed body (a raised or
     spread leg) are first swung outward about their waistband particle until clear, so that
     draping starts from a shape outside the body;
  3. kinematic draping, ``params.iterations`` iterations (:mod:`.drape`); not in the paper, optionally
     with a few reconstraining sweeps every ``params.ring_coupling_every`` iterations (:func:`couple_rings`);
  4. optional wind (:mod:`.wind`);
  5. reconstraining of the free particles (:mod:`.constraints`, Fig. 8), kept out of the body;
     not in the paper: when the free particles alone cannot meet the threshold (contacts
     farther apart than the cloth between them, or the sweeps stall) the contacts slide over
     the skin too (``params.contact_slide``), and a contact that slid off it is free again;
  6. a final push-out of every unpinned particle to ``params.margin`` outside the body.
Kinematic draping has no bending stiffness: a flared skirt that touches nothing swings in to
hang straight down (its rings compress; compression is allowed), and neighbouring columns
resting on different parts of the body (or on both sides of a raised thigh, with ring edges
through it) can be left further apart than reconstraining repairs within
``params.reconstrain_iterations`` sweeps (``DrapeResult.max_stretch`` reports it).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..kinematics.twist import exp_so3
from .collision import Collider
from .constraints import contacts_too_far, free_edge_stretch, reconstrain
from .drape import DrapeState, kinematic_pass, kinematic_step
from .fastnp import any_true, einsum
from .frame import check_transform, horizontal, invert_transform, transform_points
from .grid import SkirtGrid
from .params import DrapeParams
from .segments import hanging_pivots
from .wind import Wind, apply_wind

_DIAG_BOUND = 0.1  # metres: cap of the min_signed_distance diagnostic query
# metres: the start and lift queries are exact within this distance of the body surface and a
# lower bound beyond it (a skirt particle is not expected deeper than this inside its wearer)
_START_BOUND = 0.16


@dataclass
class DrapeResult:
    """A draped skirt.

    Attributes:
        positions: (R, C, 3) world positions, metres.
        fixed: (R, C) fixed points (waistband and particles touching the body; a contact that slid
            farther than ``params.threshold`` from the skin while reconstraining is free again).
        pivot: (R, C) flat index (``i * C + j``) of the fixed particle each particle hangs from.
        faces: (2 (R-1) C, 3) triangles of the grid as a tube (indices into ``positions.reshape(-1, 3)``).
        draped_local: (R, C, 3) pelvis-frame positions after the kinematic iterations, before wind,
            reconstraining and push-out (a warm start for the next draping).
        iterations: draping iterations that moved something (<= params.iterations).
        lifted_columns: columns whose initial shape cut into the body and were swung outward first.
        stretch_before, max_stretch: largest free-edge length / rest before and after reconstraining.
        reconstrain_sweeps: constraint sweeps done.
        min_signed_distance: smallest signed distance of the unpinned particles at the end, metres
            (capped at 0.1 m).
        wind_stopped: segments stopped by the body during the wind swing.
        times: seconds per stage ('drape': placing, lifting and the kinematic iterations; 'wind';
            'reconstrain': reconstraining and the final push-out; 'total': the whole call).
    """

    positions: np.ndarray
    fixed: np.ndarray
    pivot: np.ndarray
    faces: np.ndarray
    draped_local: np.ndarray
    iterations: int
    lifted_columns: int
    stretch_before: float
    max_stretch: float
    reconstrain_sweeps: int
    min_signed_distance: float
    wind_stopped: int = 0
    times: dict = field(default_factory=dict)


def lift_columns(state: DrapeState, outward: np.ndarray, collider: Collider,
                 params: DrapeParams) -> int:
    """Swing skirt columns that cut into the body outward about their ring-0 particle.

    A column with a particle inside the body (signed distance < 0) rotates about the axis
    ``up x outward`` through its waistband particle by ``-lift_step_deg`` steps (the far end
    moves outward and up) until all its particles are at least ``threshold`` away, at most
    ``lift_max_deg``.  In place on ``state``; returns the number of columns lifted.
    """
    R, C = state.fixed.shape
    need = (state.sd[1:] < 0).any(axis=0)
    lifted = int(np.count_nonzero(need))
    if not lifted:
        return 0
    axis = np.cross(params.up, outward)
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    Rm = exp_so3(-np.deg2rad(params.lift_step_deg) * axis)  # (C, 3, 3)
    pivot = state.P[0]
    for _ in range(int(np.ceil(params.lift_max_deg / params.lift_step_deg))):
        cols = np.nonzero(need)[0]
        old = state.P[1:, cols]
        new = pivot[cols][None] + einsum("cij,rcj->rci", Rm[cols], old - pivot[cols][None])
        # query only the particles that may have come within the threshold (lower bounds for the others)
        sd = state.sd[1:, cols] - np.sqrt(einsum("rck,rck->rc", new - old, new - old))
        near = sd < params.threshold
        exact = np.zeros(sd.shape, dtype=bool)
        if any_true(near):
            sd[near] = collider.signed_distance(new[near], upper_bound=_START_BOUND)
            exact[near] = sd[near] < _START_BOUND
        state.P[1:, cols] = new
        state.sd[1:, cols] = sd
        state.exact[1:, cols] = exact
        need[cols] = (sd < params.threshold).any(axis=0)
        if not any_true(need):
            break
    state.fixed = state.pinned | (state.sd < params.threshold)
    return lifted


def drape_skirt(skirt: SkirtGrid, pelvis_world: np.ndarray, body: Collider,
                params: DrapeParams | None = None, wind: Wind | None = None,
                start: np.ndarray | None = None) -> DrapeResult:
    """Drape ``skirt`` attached to the pelvis on the posed ``body``.

    Args:
        skirt: the grid in the pelvis frame (ring 0 = waistband, pinned to the pelvis).
        pelvis_world: (4, 4) pelvis world transform.
        body: collision body of the posed body mesh (e.g. ``CollisionBody.build(V, F)``).
        params: draping settings; wind: optional wind applied after the draping iterations.
        start: optional (R, C, 3) pelvis-frame positions to drape from instead of the rest shape,
            e.g. ``previous.draped_local`` when re-draping after a small pose change (warm start:
            far fewer iterations; the result then depends on the previous one).  Ring 0 is
            always the skirt's waistband.
    """
    params = params or DrapeParams()
    T = check_transform(pelvis_world, f"{skirt.name}: pelvis_world")
    t0 = time.perf_counter()
    R, C = skirt.shape
    if start is None:
        P = skirt.place(T)
    else:
        local = np.array(start, dtype=np.float64)
        if local.shape != (R, C, 3) or not np.all(np.isfinite(local)):
            raise ValueError(f"{skirt.name}: start must be finite ({R}, {C}, 3) pelvis-frame positions, "
                             f"got shape {local.shape}")
        local[0] = skirt.local[0]
        P = transform_points(T, local)
    pinned = np.zeros((R, C), dtype=bool)
    pinned[0] = True
    sd = body.signed_distance(P.reshape(-1, 3), upper_bound=_START_BOUND).reshape(R, C)
    state = DrapeState(P, pinned | ((sd >= 0) & (sd < params.threshold)), pinned, sd, sd < _START_BOUND)
    outward = horizontal(P[0] - T[:3, 3], params.up)
    bad = np.linalg.norm(outward, axis=1) < 1e-9
    if bad.any():
        raise ValueError(f"{skirt.name}: waistband column {int(np.argmax(bad))} lies on the pelvis' "
                         "vertical axis; the outward direction is undefined")
    lifted = lift_columns(state, outward, body, params)
    if params.ring_coupling_every:  # the couplings join the columns: the iterations stay in step
        for _ in range(params.iterations):
            if not kinematic_step(state, body, params):
                break
            if state.iterations % params.ring_coupling_every == 0:
                couple_rings(state, body, skirt.rest_vertical, skirt.rest_horizontal, params)
    else:
        while kinematic_pass(state, body, params):
            pass
    t1 = time.perf_counter()
    draped_local = transform_points(invert_transform(T), state.P)
    stopped = 0
    if wind is not None:
        stopped = apply_wind(state, body, wind.world_direction(T[:3, :3], params.up), wind.force_deg, params)
    t2 = time.perf_counter()
    rv, rh = skirt.rest_vertical, skirt.rest_horizontal
    before = free_edge_stretch(state.P, state.fixed, rv, rh)
    P, sweeps, sd, slid = settle(state, body, rv, rh, params)
    t3 = time.perf_counter()
    fixed = state.fixed & ~(slid & (sd >= params.threshold))  # slid off the skin: free again
    min_sd = float(sd[~state.pinned].min())
    after = free_edge_stretch(P, fixed, rv, rh)
    result = DrapeResult(P, fixed, hanging_pivots(fixed, P), skirt.faces(),
                         draped_local, state.iterations, lifted, before, after, sweeps, min_sd, stopped)
    result.times = {"drape": t1 - t0, "wind": t2 - t1, "reconstrain": t3 - t2, "total": time.perf_counter() - t0}
    return result


def couple_rings(state: DrapeState, body: Collider, rest_vertical: np.ndarray, rest_horizontal: np.ndarray,
                 params: DrapeParams) -> int:
    """``params.ring_coupling_sweeps`` reconstraining sweeps of the free particles during the draping (kept
    out of the body), in place; the particles moved get their distances queried again. Returns how many moved."""
    P, _ = reconstrain(state.P, (~state.fixed).astype(np.float64), rest_vertical, rest_horizontal,
                       params.max_stretch, params.ring_coupling_sweeps, params.reconstrain_target,
                       collider=body, margin=params.margin, distance=_unpinned_distance(state),
                       relaxation=params.reconstrain_relaxation)
    moved = np.any(P != state.P, axis=-1)
    if moved.any():
        state.P = P
        state.sd[moved] = body.signed_distance(P[moved], upper_bound=params.query_bound)
        state.exact[moved] = state.sd[moved] < params.query_bound
        state.fixed = (state.fixed & ~moved) | state.pinned  # a contact pushed off the skin hangs again
        state.layout = None  # the far ends moved: segments are re-read
    return int(np.count_nonzero(moved))


def _unpinned_distance(state: DrapeState) -> np.ndarray:
    """(R, C) distances for reconstraining's push-out: +inf on the pinned waistband, which stays on the pelvis
    even where the pelvis' ring lies inside the body mesh (reconstraining pushes out only what is near the body)."""
    return np.where(state.pinned, np.inf, state.sd)


def settle(state: DrapeState, body: Collider, rest_vertical: np.ndarray, rest_horizontal: np.ndarray,
           params: DrapeParams) -> tuple[np.ndarray, int, np.ndarray, np.ndarray]:
    """Reconstrain the free particles (Fig. 8), keeping them out of the body, then push every
    unpinned particle (fixed ones too) to ``margin`` outside it.

    When the free particles alone cannot meet the threshold (contacts farther apart than the cloth
    between them allows), the contacts get ``params.contact_slide`` as inverse mass and slide.

    Returns positions (R, C, 3), the number of constraint sweeps, the (R, C) signed distances
    of the unpinned particles afterwards (lower bounds beyond ~0.1 m; 0 for the pinned ones) and
    the (R, C) mask of the contacts that slid.
    """
    free = (~state.fixed).astype(np.float64)
    slide = None
    if params.contact_slide > 0:
        slide = np.where(state.fixed & ~state.pinned, params.contact_slide, free)
        if contacts_too_far(state.P, state.fixed, rest_vertical, rest_horizontal, params.max_stretch):
            free = slide  # the free particles alone cannot meet the threshold: slide from the start
    P, sweeps = reconstrain(state.P, free, rest_vertical, rest_horizontal, params.max_stretch,
                            params.reconstrain_iterations, params.reconstrain_target,
                            collider=body, margin=params.margin,
                            distance=_unpinned_distance(state), stall_weights=slide,
                            relaxation=params.reconstrain_relaxation,
                            give_up_after=params.reconstrain_give_up_after,
                            momentum=params.reconstrain_momentum, momentum_above=params.reconstrain_momentum_above)
    slid = state.fixed & np.any(P != state.P, axis=-1)
    movable = ~state.pinned
    # bounded: reconstraining kept every particle out of the body or within its reach
    sd = np.zeros(movable.shape)  # the pinned waistband: on the pelvis
    push = getattr(body, "push_out_with_distance", None)
    if push is not None:
        P[movable], sd[movable] = push(P[movable], params.margin, _DIAG_BOUND)
    else:
        P[movable] = body.push_out(P[movable], params.margin, upper_bound=params.query_bound)
        sd[movable] = body.signed_distance(P[movable], upper_bound=_DIAG_BOUND)
    return P, sweeps, sd, slid
