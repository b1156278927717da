"""Zero-phase filtering of rotation curves as a unit: quaternions (sign-continuous, renormalised), axis-angle."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from .runs import consecutive_runs
from .zero_phase import DEFAULT_ORDER, FilterError, min_run_length, zero_phase_lowpass


def sign_continuous(q: np.ndarray, frames: np.ndarray | None = None) -> np.ndarray:
    """(F, 4) quaternions with signs flipped so consecutive samples have a non-negative dot product.

    With ``frames``, continuity is enforced within each run of consecutive frames only.
    """
    q = np.array(q, dtype=np.float64)
    runs = [slice(0, len(q))] if frames is None else consecutive_runs(frames)
    for run in runs:
        for i in range(run.start + 1, run.stop):
            if np.dot(q[i], q[i - 1]) < 0:
                q[i] = -q[i]
    return q


def filter_quaternions(q: np.ndarray, frames: np.ndarray, fps: float, cutoff_hz: float,
                       order: int = DEFAULT_ORDER) -> np.ndarray:
    """(F, 4) quaternions (any component order) low-passed as a unit, run by run.

    Each run long enough to filter is normalised, made sign-continuous, filtered and renormalised;
    shorter runs (``min_run_length``) are returned exactly as given.
    """
    q = np.asarray(q, dtype=np.float64)
    if q.ndim != 2 or q.shape[1] != 4:
        raise FilterError(f"quaternions must have shape (F, 4), got {q.shape}")
    norms = np.linalg.norm(q, axis=1)
    if np.any(norms < 1e-9):
        raise FilterError(f"zero quaternion at sample {int(np.argmax(norms < 1e-9))}")
    out = q.copy()
    for run in consecutive_runs(frames):
        if run.stop - run.start >= min_run_length(order):
            qc = sign_continuous(q[run] / norms[run, None])
            y = zero_phase_lowpass(qc, np.asarray(frames)[run], fps, cutoff_hz, order)
            out[run] = y / np.linalg.norm(y, axis=1, keepdims=True)
    return out


def filter_axis_angles(aa: np.ndarray, frames: np.ndarray, fps: float, cutoff_hz: float,
                       order: int = DEFAULT_ORDER) -> np.ndarray:
    """(F, 4) Blender axis-angle ``(angle rad, x, y, z)`` filtered through quaternions; returns the same layout."""
    aa = np.asarray(aa, dtype=np.float64)
    if aa.ndim != 2 or aa.shape[1] != 4:
        raise FilterError(f"axis-angle values must have shape (F, 4), got {aa.shape}")
    axis = aa[:, 1:]
    n = np.linalg.norm(axis, axis=1, keepdims=True)
    axis = np.where(n > 1e-12, axis / np.where(n > 1e-12, n, 1.0), [0.0, 1.0, 0.0])
    xyzw = Rotation.from_rotvec(axis * aa[:, :1]).as_quat()
    filtered = Rotation.from_quat(filter_quaternions(xyzw, frames, fps, cutoff_hz, order))
    rv = filtered.as_rotvec()
    angle = np.linalg.norm(rv, axis=1)
    out_axis = np.where(angle[:, None] > 1e-12, rv / np.where(angle > 1e-12, angle, 1.0)[:, None], aa[:, 1:])
    out = np.column_stack([angle, out_axis])
    for run in consecutive_runs(frames):
        if run.stop - run.start < min_run_length(order):
            out[run] = aa[run]
    return out
