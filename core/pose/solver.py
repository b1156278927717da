"""Twist-based pose estimation from point-line correspondences (paper §2.1, eqs. 6-8).

Residual of correspondence i (eq. 6): ``r_i = X_i x n_i - m_i`` with X_i the posed model point
and (n_i, m_i) the Plücker line of its image point.  With n_i a unit vector ``r_i`` is a
3-vector orthogonal to the line whose length is the perpendicular distance of X_i from the line
(metres; = |X_i - c| sin(angle at the camera centre c)).

Linearisation (eq. 7/8): the posed point moves as ``X + J delta`` for a pose increment delta
(the skin's Jacobian, :meth:`KinematicChain.retract` parametrisation), so
``r(delta) = r + (J delta) x n = r - [n]_x J delta``: the rows are ``A = -[n]_x J`` and
``A delta = -r`` (rank 2 per correspondence).  All cameras' rows are stacked into one system,
weighted by the robust weights, optionally normalised by depth: ``normalise="angle"`` divides
by the distance of X from the line's origin (the camera centre), making the residual the sine
of the angle at the camera, ``"pixels"`` further multiplies by the camera's focal length so the
residual approximates the reprojection error in pixels (maximum likelihood under pixel noise;
otherwise far cameras get more weight than their pixel accuracy deserves). The depths are
re-evaluated once per iteration.  Plus rows of a weak temporal prior
``sqrt(w_k) (x - x_prev)_k`` (root part in the increment parametrisation, see
:meth:`KinematicChain.local`).

The damped system (Levenberg-Marquardt with Marquardt's diagonal scaling) is solved by a
Cholesky factorisation of the normal equations by default: with the damping the matrix is
always positive definite, and on the tracker's systems (about 7000 x 20, two iterations) a
solve took 21 ms against 32 ms with Householder QR of the stacked rows and 26 ms with SVD lstsq
(loaded 2-core machine; docs/BENCHMARKS.md, "Packages, tests and the rest"), the poses agreeing
to 5e-14 (``method="qr"``, as the paper, and ``"lstsq"`` remain available).  Squaring the
condition number is harmless here: the columns are angles and metres of similar scale and the
damping keeps the matrix positive definite.  Joint limits are enforced by an active set: DoFs
whose step would leave their range are fixed at the bound and the rest re-solved.  The root
update goes through the exponential map; angles add.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal, Protocol

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike

from ..kinematics.chain import ChainPose, KinematicChain
from ..kinematics.twist import hat_so3, so3_left_jacobian
from ..correspondence.target_lines import CorrespondenceError, LineCorrespondences


class PointModel(Protocol):
    """What the solver needs of a model (e.g. :class:`~drapecap.core.kinematics.Skin`)."""

    chain: KinematicChain

    def pose_points(self, fk: ChainPose, indices: ArrayLike | None = None) -> np.ndarray: ...

    def jacobian(self, fk: ChainPose, indices: ArrayLike | None = None) -> tuple[np.ndarray, np.ndarray]: ...


@dataclass
class SolverOptions:
    """Iteration controls.

    Attributes:
        max_iterations: linearisations at most.
        step_tolerance: converged when the largest step entry is below this (rad or m).
        damping: initial Levenberg-Marquardt lambda (times diag of the normal matrix).
        adaptive_damping: lambda / 10 after an accepted step, x 10 and retry after a rejected one.
        max_damping: give up a step (converged at a minimum) beyond this lambda.
        normalise: ``"none"`` (residuals in metres), ``"angle"`` (divided by the distance of the
            point from its line's origin; needs ``origins``) or ``"pixels"`` (times the focal
            length too; needs ``origins`` and ``focal``).
        method: ``"cholesky"`` (normal equations), ``"qr"`` (Householder) or ``"lstsq"`` (SVD).
        enforce_limits: keep joint angles within the chain's limits.
    """

    max_iterations: int = 50
    step_tolerance: float = 1e-10
    damping: float = 1e-6
    adaptive_damping: bool = True
    max_damping: float = 1e8
    normalise: Literal["none", "angle", "pixels"] = "none"
    method: Literal["cholesky", "qr", "lstsq"] = "cholesky"
    enforce_limits: bool = True


@dataclass
class TemporalPrior:
    """Weak pull towards a previous pose.

    Attributes:
        pose: (P,) previous pose vector.
        weights: (P,) per-parameter weights of the squared difference in the increment
            parametrisation (root rotation vector rad, root joint displacement m, angles rad);
            the data cost is in m^2, so an angle weight is in m^2 / rad^2.
    """

    pose: np.ndarray
    weights: np.ndarray
    tilt: "TiltPrior | None" = None


@dataclass
class TiltPrior:
    """Weak pull of the root's tilt about one of its own axes towards a value (e.g. the pelvis upright).

    Attributes:
        axis: (3,) the root's axis in rest world coordinates (the pelvis' medio-lateral axis).
        up: (3,) world up.
        target: tilt to pull towards, rad (0 = as in the rest pose).
        weight: weight of the squared tilt difference, in the data cost's units per rad^2.
    """

    axis: np.ndarray
    up: np.ndarray
    target: float
    weight: float


def root_tilt(R: np.ndarray, axis: np.ndarray, up: np.ndarray) -> tuple[float, np.ndarray]:
    """(tilt rad, (3,) posed axis): the angle about the posed ``axis`` (R axis) from world ``up`` to the
    root's own up (R up), both projected onto the plane normal to that axis; 0 in the rest pose."""
    lat = R @ axis
    lat = lat / np.linalg.norm(lat)
    u = R @ up
    w = up - np.dot(up, lat) * lat
    u = u - np.dot(u, lat) * lat
    return float(np.arctan2(np.dot(np.cross(w, u), lat), np.dot(w, u))), lat


@dataclass
class PoseSolution:
    """Result of :func:`solve_pose`.

    Attributes:
        pose: (P,) estimated pose vector.
        fk: its forward kinematics.
        cost_history: total cost (weighted data + prior) before the first and after every
            accepted iteration; data part in m^2 (sin^2 for ``"angle"``, px^2 for ``"pixels"``).
        rms_history: unweighted RMS point-to-line distance (m) at the same poses.
        iterations: number of linearisations performed.
        converged: the step fell below ``step_tolerance`` or no damping could reduce the cost.
        reason: why the iteration stopped.
    """

    pose: np.ndarray
    fk: ChainPose
    cost_history: list[float] = field(default_factory=list)
    rms_history: list[float] = field(default_factory=list)
    iterations: int = 0
    converged: bool = False
    reason: str = ""


def line_residuals(X: np.ndarray, corr: LineCorrespondences) -> np.ndarray:
    """(M, 3) residuals ``X x n - m`` of posed points (M, 3); length = point-line distance, metres."""
    return np.cross(X, corr.n) - corr.m


def line_rows(J: np.ndarray, n: np.ndarray) -> np.ndarray:
    """(M, 3, P) rows ``A = -[n]_x J`` with ``r(delta) ~ r + A delta`` for Jacobians J (M, 3, P)."""
    return -hat_so3(n) @ J


def solve_pose(model: PointModel, corr: LineCorrespondences, x0: ArrayLike, options: SolverOptions | None = None,
               prior: TemporalPrior | None = None) -> PoseSolution:
    """Estimate the pose that puts the model points on their lines.

    Args:
        model: posed points and Jacobians (a :class:`Skin`).
        corr: correspondences (model point index, line, weight).
        x0: (P,) start pose; clamped to the joint limits first when limits are enforced.
        options: iteration controls (defaults: :class:`SolverOptions`).
        prior: optional temporal prior.
    Returns:
        the solution with per-iteration costs and RMS distances.
    """
    opt = options or SolverOptions()
    chain = model.chain
    layout = chain.layout
    P = layout.size
    x = layout.check(x0, "start pose")
    if opt.enforce_limits:
        x = chain.clamp(x)
    if opt.normalise not in ("none", "angle", "pixels"):
        raise ValueError(f"solve_pose: normalise must be 'none', 'angle' or 'pixels', got {opt.normalise!r}")
    if opt.method not in ("cholesky", "qr", "lstsq"):
        raise ValueError(f"solve_pose: method must be 'cholesky', 'qr' or 'lstsq', got {opt.method!r}")
    if opt.normalise != "none" and corr.origins is None:
        raise CorrespondenceError(f"{corr.source}: normalise={opt.normalise!r} needs line origins (camera centres)")
    if opt.normalise == "pixels" and corr.focal is None:
        raise CorrespondenceError(f"{corr.source}: normalise='pixels' needs focal lengths")
    if prior is not None:
        prior_pose = layout.check(prior.pose, "temporal prior pose")
        prior_w = np.asarray(prior.weights, dtype=np.float64).reshape(-1)
        if prior_w.shape != (P,) or not np.all(np.isfinite(prior_w)) or np.any(prior_w < 0):
            raise ValueError(f"temporal prior: weights must be ({P},) finite and non-negative")
    lo = np.r_[np.full(6, -np.inf), chain.limits[:, 0]] if opt.enforce_limits else np.full(P, -np.inf)
    hi = np.r_[np.full(6, np.inf), chain.limits[:, 1]] if opt.enforce_limits else np.full(P, np.inf)

    sw_data = np.sqrt(corr.weights)

    def evaluate(xv: np.ndarray, scale: np.ndarray | None) -> tuple[float, float, ChainPose]:
        """Cost, rms, fk, points at a pose; ``scale`` the per-correspondence row factor."""
        fk = chain.forward(xv)
        X = model.pose_points(fk, corr.indices)
        r = line_residuals(X, corr)
        d2 = np.einsum("ij,ij->i", r, r)
        s = sw_data if scale is None else sw_data * scale
        cost = float(np.sum(s**2 * d2))
        if prior is not None:
            cost += float(np.sum(prior_w * chain.local(prior_pose, xv) ** 2))
            if prior.tilt is not None:
                t = prior.tilt
                cost += t.weight * (root_tilt(fk.root[:3, :3], t.axis, t.up)[0] - t.target) ** 2
        rms = float(np.sqrt(np.mean(d2))) if len(d2) else 0.0
        return cost, rms, fk

    def depth_scale(fk: ChainPose) -> np.ndarray | None:
        if opt.normalise == "none":
            return None
        X = model.pose_points(fk, corr.indices)
        inv_depth = 1.0 / np.maximum(np.linalg.norm(X - corr.origins, axis=1), 1e-9)
        return inv_depth * corr.focal if opt.normalise == "pixels" else inv_depth

    fk = chain.forward(x)
    scale = depth_scale(fk)
    cost, rms, fk = evaluate(x, scale)
    sol = PoseSolution(pose=x, fk=fk, cost_history=[cost], rms_history=[rms])
    lam = opt.damping
    for it in range(opt.max_iterations):
        sol.iterations = it + 1
        S, s = _linear_system(model, fk, corr, sw_data if scale is None else sw_data * scale,
                              prior_pose if prior is not None else None, prior_w if prior is not None else None, x,
                              prior.tilt if prior is not None else None)
        H = S.T @ S
        g = S.T @ s
        diag = np.diag(H).copy()
        diag += 1e-12 * max(float(np.mean(diag)), 1e-30)  # floor: unobservable DoFs stay put
        accepted = False
        while True:
            delta = _bounded_step(S, s, H, g, lam * diag, x, lo, hi, opt.method)
            x_new = chain.retract(x, delta)
            if opt.enforce_limits:
                x_new = chain.clamp(x_new)  # removes rounding beyond a bound
            cost_new, rms_new, fk_new = evaluate(x_new, scale)
            if cost_new <= cost or not opt.adaptive_damping:
                accepted = True
                break
            lam *= 10
            if lam > opt.max_damping:
                break
        if not accepted:
            sol.converged, sol.reason = True, "no step reduces the cost (at a minimum)"
            break
        x, fk = x_new, fk_new
        if opt.adaptive_damping:
            lam = max(lam / 10, 1e-12)
        step = float(np.max(np.abs(delta))) if P else 0.0
        new_scale = depth_scale(fk)
        if new_scale is not None:
            scale = new_scale
            cost_new, rms_new, fk = evaluate(x, scale)
        cost = cost_new
        sol.cost_history.append(cost)
        sol.rms_history.append(rms_new)
        if step < opt.step_tolerance:
            sol.converged, sol.reason = True, f"step {step:.2e} below tolerance"
            break
    else:
        sol.reason = f"stopped after max_iterations={opt.max_iterations}"
    sol.pose, sol.fk = x, fk
    return sol


def _linear_system(model: PointModel, fk: ChainPose, corr: LineCorrespondences, row_scale: np.ndarray,
                   prior_pose: np.ndarray | None, prior_w: np.ndarray | None, x: np.ndarray,
                   tilt: TiltPrior | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Stacked (R, P) matrix S and (R,) right side s; the step minimises |S delta - s|^2."""
    uniq, inverse = np.unique(corr.indices, return_inverse=True)  # a point seen by several cameras
    X, J = model.jacobian(fk, uniq)
    X, J = X[inverse], J[inverse]
    A = line_rows(J, corr.n) * row_scale[:, None, None]
    b = -line_residuals(X, corr) * row_scale[:, None]
    S, s = A.reshape(-1, A.shape[-1]), b.reshape(-1)
    if prior_pose is not None:
        chain = model.chain
        e = chain.local(prior_pose, x)
        Jp = np.eye(x.size)
        Jp[:3, :3] = np.linalg.inv(so3_left_jacobian(e[:3]))  # d log(exp(d) R R_prev^T) / d d
        sw = np.sqrt(prior_w)
        keep = sw > 0
        S = np.vstack([S, sw[keep, None] * Jp[keep]])
        s = np.concatenate([s, -sw[keep] * e[keep]])
    if tilt is not None and tilt.weight > 0:
        angle, lat = root_tilt(fk.root[:3, :3], tilt.axis, tilt.up)
        row = np.zeros(x.size)
        row[:3] = lat  # turning the root by delta[:3] (world axes) changes its tilt by lat . delta[:3]
        S = np.vstack([S, np.sqrt(tilt.weight) * row[None]])
        s = np.concatenate([s, [-np.sqrt(tilt.weight) * (angle - tilt.target)]])
    return S, s


def _bounded_step(S: np.ndarray, s: np.ndarray, H: np.ndarray, g: np.ndarray, damp: np.ndarray, x: np.ndarray,
                  lo: np.ndarray, hi: np.ndarray, method: str) -> np.ndarray:
    """Damped least-squares step with an active set keeping ``x + delta`` within [lo, hi]."""
    P = x.size
    free = np.ones(P, dtype=bool)
    delta = np.zeros(P)
    for _ in range(P + 1):
        fixed = ~free
        if method == "cholesky":
            rhs = g[free] - H[np.ix_(free, fixed)] @ delta[fixed]
            Hf = H[np.ix_(free, free)] + np.diag(damp[free])
            delta[free] = scipy.linalg.cho_solve(scipy.linalg.cho_factor(Hf), rhs)
        else:
            rhs = np.concatenate([s - S[:, fixed] @ delta[fixed], np.zeros(int(free.sum()))])
            Sf = np.vstack([S[:, free], np.diag(np.sqrt(damp[free]))])
            if method == "qr":
                Q, R = np.linalg.qr(Sf)
                delta[free] = scipy.linalg.solve_triangular(R, Q.T @ rhs)
            else:
                delta[free] = np.linalg.lstsq(Sf, rhs, rcond=None)[0]
        new = x + delta
        out = free & ((new < lo) | (new > hi))
        if not np.any(out):
            return delta
        delta[out] = np.clip(new[out], lo[out], hi[out]) - x[out]
        free &= ~out
    return delta
