"""Twists: so(3) / se(3) hat and vee, exponential and log maps (paper eqs. 1-5).

Twist coordinates follow the paper's order ``xi = (omega, v)`` (eq. 4): the first three entries
are the rotation part (radians when scaled by theta), the last three the translation part
(metres).  The 4x4 matrix form is eq. 5::

    hat(xi) = [[hat(omega), v],
               [0 0 0,      0]]

All functions are vectorised over leading axes: ``(..., 3)`` -> ``(..., 3, 3)`` and so on.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

_SMALL = 1e-2  # below this rotation angle (rad) the Rodrigues coefficients use Taylor series


def hat_so3(w: ArrayLike) -> np.ndarray:
    """(..., 3) vectors -> (..., 3, 3) skew-symmetric matrices with ``hat(w) @ x == w x x`` (eq. 3)."""
    w = np.asarray(w, dtype=np.float64)
    if w.shape[-1:] != (3,):
        raise ValueError(f"hat_so3: expected (..., 3), got shape {w.shape}")
    W = np.zeros(w.shape[:-1] + (3, 3))
    W[..., 0, 1], W[..., 0, 2] = -w[..., 2], w[..., 1]
    W[..., 1, 0], W[..., 1, 2] = w[..., 2], -w[..., 0]
    W[..., 2, 0], W[..., 2, 1] = -w[..., 1], w[..., 0]
    return W


def vee_so3(W: ArrayLike) -> np.ndarray:
    """(..., 3, 3) skew-symmetric matrices -> (..., 3) vectors (inverse of :func:`hat_so3`)."""
    W = np.asarray(W, dtype=np.float64)
    if W.shape[-2:] != (3, 3):
        raise ValueError(f"vee_so3: expected (..., 3, 3), got shape {W.shape}")
    return np.stack([W[..., 2, 1], W[..., 0, 2], W[..., 1, 0]], axis=-1)


def hat_se3(xi: ArrayLike) -> np.ndarray:
    """(..., 6) twists (omega, v) -> (..., 4, 4) twist matrices (eq. 5)."""
    xi = np.asarray(xi, dtype=np.float64)
    if xi.shape[-1:] != (6,):
        raise ValueError(f"hat_se3: expected (..., 6), got shape {xi.shape}")
    X = np.zeros(xi.shape[:-1] + (4, 4))
    X[..., :3, :3] = hat_so3(xi[..., :3])
    X[..., :3, 3] = xi[..., 3:]
    return X


def vee_se3(X: ArrayLike) -> np.ndarray:
    """(..., 4, 4) twist matrices -> (..., 6) twists (omega, v)."""
    X = np.asarray(X, dtype=np.float64)
    if X.shape[-2:] != (4, 4):
        raise ValueError(f"vee_se3: expected (..., 4, 4), got shape {X.shape}")
    return np.concatenate([vee_so3(X[..., :3, :3]), X[..., :3, 3]], axis=-1)


def _rodrigues_coefficients(theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A = sin t / t, B = (1 - cos t) / t^2, C = (t - sin t) / t^3, accurate for all t >= 0."""
    t2 = theta * theta
    small = theta < _SMALL
    ts = np.where(small, 1.0, theta)  # avoid 0/0 in the branch that is discarded
    A = np.where(small, 1 - t2 / 6 * (1 - t2 / 20 * (1 - t2 / 42)), np.sin(ts) / ts)
    B = np.where(small, 0.5 - t2 / 24 * (1 - t2 / 30 * (1 - t2 / 56)), 2 * np.sin(ts / 2) ** 2 / ts**2)
    C = np.where(small, 1 / 6 - t2 / 120 * (1 - t2 / 42 * (1 - t2 / 72)), (ts - np.sin(ts)) / ts**3)
    return A, B, C


def exp_so3(w: ArrayLike) -> np.ndarray:
    """(..., 3) rotation vectors (axis * angle, rad) -> (..., 3, 3) rotations (Rodrigues formula)."""
    w = np.asarray(w, dtype=np.float64)
    W = hat_so3(w)
    A, B, _ = _rodrigues_coefficients(np.linalg.norm(w, axis=-1))
    return np.eye(3) + A[..., None, None] * W + B[..., None, None] * (W @ W)


def so3_left_jacobian(w: ArrayLike) -> np.ndarray:
    """(..., 3) rotation vectors -> (..., 3, 3) left Jacobian ``I + B hat(w) + C hat(w)^2``.

    It maps the translation part of a twist to the translation of its exponential,
    ``exp_se3((w, v))[:3, 3] == so3_left_jacobian(w) @ v``, and satisfies
    ``d log(exp(d) R) / d d |_{d=0} == inv(so3_left_jacobian(log R))``.
    """
    w = np.asarray(w, dtype=np.float64)
    W = hat_so3(w)
    _, B, C = _rodrigues_coefficients(np.linalg.norm(w, axis=-1))
    return np.eye(3) + B[..., None, None] * W + C[..., None, None] * (W @ W)


def exp_se3(xi: ArrayLike) -> np.ndarray:
    """(..., 6) twists theta * (omega, v) -> (..., 4, 4) rigid motions ``exp(theta hat(xi))`` (eq. 1).

    Closed form (Rodrigues): ``R = exp_so3(omega)``, ``t = so3_left_jacobian(omega) @ v``.
    """
    xi = np.asarray(xi, dtype=np.float64)
    if xi.shape[-1:] != (6,):
        raise ValueError(f"exp_se3: expected (..., 6), got shape {xi.shape}")
    M = np.zeros(xi.shape[:-1] + (4, 4))
    M[..., :3, :3] = exp_so3(xi[..., :3])
    M[..., :3, 3] = np.einsum("...ij,...j->...i", so3_left_jacobian(xi[..., :3]), xi[..., 3:])
    M[..., 3, 3] = 1.0
    return M


def log_so3(R: ArrayLike) -> np.ndarray:
    """(..., 3, 3) rotations -> (..., 3) rotation vectors with angle in [0, pi].

    Uses atan2 for the angle and, within 0.01 rad of pi, the symmetric part for the axis, so it
    is accurate everywhere (at exactly pi either of the two equivalent vectors is returned).
    """
    R = np.asarray(R, dtype=np.float64)
    if R.shape[-2:] != (3, 3):
        raise ValueError(f"log_so3: expected (..., 3, 3), got shape {R.shape}")
    a = vee_so3(R - np.swapaxes(R, -1, -2)) / 2  # sin(theta) * axis
    s = np.linalg.norm(a, axis=-1)
    c = (np.trace(R, axis1=-2, axis2=-1) - 1) / 2
    theta = np.arctan2(s, c)
    A, _, _ = _rodrigues_coefficients(theta)
    w = a / A[..., None]
    near_pi = theta > np.pi - _SMALL
    if np.any(near_pi):
        Rn, an, tn = R[near_pi], a[near_pi], theta[near_pi]
        S = (Rn + np.swapaxes(Rn, -1, -2)) / 2 - np.cos(tn)[:, None, None] * np.eye(3)
        S = S / (1 - np.cos(tn))[:, None, None]  # = axis axis^T
        k = np.argmax(np.diagonal(S, axis1=-2, axis2=-1), axis=-1)
        axis = S[np.arange(len(k)), :, k]
        axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
        sign = np.where(np.einsum("ni,ni->n", axis, an) < 0, -1.0, 1.0)
        w[near_pi] = axis * (sign * tn)[:, None]
    return w


def log_se3(M: ArrayLike) -> np.ndarray:
    """(..., 4, 4) rigid motions -> (..., 6) twists (omega, v) with ``exp_se3(log_se3(M)) == M``."""
    M = np.asarray(M, dtype=np.float64)
    if M.shape[-2:] != (4, 4):
        raise ValueError(f"log_se3: expected (..., 4, 4), got shape {M.shape}")
    w = log_so3(M[..., :3, :3])
    v = np.linalg.solve(so3_left_jacobian(w), M[..., :3, 3:4])[..., 0]
    return np.concatenate([w, v], axis=-1)


def rotation_twist(omega: ArrayLike, q: ArrayLike) -> np.ndarray:
    """Twist of a pure rotation (no pitch) about the line through ``q`` with direction ``omega``.

    Args:
        omega: (..., 3) unit axis directions.
        q: (..., 3) points on the axes, metres.
    Returns:
        (..., 6) twists ``(omega, -omega x q)`` in the paper's order (omega, v).
    """
    omega = np.asarray(omega, dtype=np.float64)
    q = np.asarray(q, dtype=np.float64)
    omega, q = np.broadcast_arrays(omega, q)
    return np.concatenate([omega, -np.cross(omega, q)], axis=-1)
