"""Carry a draped grid's shape over to the user's own skirt mesh (its topology, UVs and materials kept).

Every vertex of the user's mesh is given fractional grid coordinates (ring, column) once, in the rest
pose: the nearest point of a dense bilinear sampling of the grid's quads. A draped grid then moves each
vertex to the bilinear interpolation of the four particles around it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree


@dataclass
class GridCoordinates:
    """Fractional grid coordinates of K points.

    Attributes:
        ring: (K,) in [0, R - 1]; column: (K,) in [0, C) (columns wrap: C == 0).
        distance: (K,) metres from each point to the grid surface in the rest pose.
    """

    ring: np.ndarray
    column: np.ndarray
    distance: np.ndarray


def grid_coordinates(grid: np.ndarray, points: np.ndarray, subdivisions: int = 8) -> GridCoordinates:
    """Coordinates of (K, 3) ``points`` on the (R, C, 3) tube ``grid`` (same frame, metres)."""
    G = np.asarray(grid, float)
    R, C, _ = G.shape
    s = (np.arange(subdivisions * (R - 1) + 1)) / subdivisions
    t = (np.arange(subdivisions * C)) / subdivisions
    rr, cc = np.meshgrid(s, t, indexing="ij")
    samples = interpolate_grid(G, rr.ravel(), cc.ravel())
    d, idx = cKDTree(samples).query(np.asarray(points, float))
    return GridCoordinates(ring=rr.ravel()[idx], column=cc.ravel()[idx], distance=d)


def interpolate_grid(grid: np.ndarray, ring: np.ndarray, column: np.ndarray) -> np.ndarray:
    """(K, 3) bilinear positions on the (R, C, 3) tube grid at fractional (K,) ``ring`` and ``column``."""
    G = np.asarray(grid, float)
    R, C, _ = G.shape
    r0 = np.clip(np.floor(ring).astype(int), 0, R - 2)
    fr = (np.asarray(ring) - r0)[:, None]
    c0 = np.floor(column).astype(int) % C
    fc = (np.asarray(column) - np.floor(column))[:, None]
    c1 = (c0 + 1) % C
    top = G[r0, c0] * (1 - fc) + G[r0, c1] * fc
    bottom = G[r0 + 1, c0] * (1 - fc) + G[r0 + 1, c1] * fc
    return top * (1 - fr) + bottom * fr
