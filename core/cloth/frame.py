"""Frame conventions of the cloth model (pelvis local frame, Blender convention).

The skirt grid is stored in the pelvis' local frame: +Z up, the subject faces -Y (forward),
+X is the subject's left side (Blender's ``.L``).  World up for draping is +Z (Blender).
Column ``j`` of a skirt grid lies at angle ``psi_j = 2 pi j / columns`` counter-clockwise about
+Z seen from above, measured from the forward axis: direction ``(sin psi, -cos psi, 0)``, so
column 0 is at the front, ``columns / 4`` at the left, ``columns / 2`` at the back.
"""

from __future__ import annotations

import numpy as np

UP_LOCAL = np.array([0.0, 0.0, 1.0])
FORWARD_LOCAL = np.array([0.0, -1.0, 0.0])
LEFT_LOCAL = np.array([1.0, 0.0, 0.0])
WORLD_UP = np.array([0.0, 0.0, 1.0])


def column_directions(columns: int) -> np.ndarray:
    """(columns, 3) unit horizontal directions of the grid columns in the pelvis frame."""
    psi = 2.0 * np.pi * np.arange(columns) / columns
    return np.stack([np.sin(psi), -np.cos(psi), np.zeros(columns)], axis=1)


def transform_points(T: np.ndarray, X: np.ndarray) -> np.ndarray:
    """Apply a (4, 4) rigid transform to (..., 3) points."""
    T = np.asarray(T, dtype=np.float64)
    return X @ T[:3, :3].T + T[:3, 3]


def invert_transform(T: np.ndarray) -> np.ndarray:
    """Inverse of a (4, 4) rigid transform (rotation transposed)."""
    out = np.eye(4)
    out[:3, :3] = T[:3, :3].T
    out[:3, 3] = -T[:3, :3].T @ T[:3, 3]
    return out


def check_transform(T: np.ndarray, what: str) -> np.ndarray:
    """Validate a (4, 4) rigid transform; raises ValueError naming ``what``."""
    T = np.asarray(T, dtype=np.float64)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise ValueError(f"{what}: expected a finite (4, 4) matrix, got shape {T.shape}")
    Rm = T[:3, :3]
    if not np.allclose(Rm @ Rm.T, np.eye(3), atol=1e-6) or np.linalg.det(Rm) < 0:
        raise ValueError(f"{what}: the 3x3 part is not a rotation (scale or shear is not supported)")
    return T


def horizontal(v: np.ndarray, up: np.ndarray = WORLD_UP) -> np.ndarray:
    """(..., 3) vectors with their component along ``up`` removed."""
    return v - (v @ up)[..., None] * up
