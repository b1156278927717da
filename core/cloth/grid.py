"""The skirt as a particle grid (rings x columns, ring 0 = waistband) in the pelvis frame."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .frame import check_transform, column_directions, transform_points


@dataclass
class SkirtGrid:
    """A skirt particle grid.

    Attributes:
        local: (R, C, 3) particle positions in the pelvis local frame, metres; ring 0 is the
            waistband, columns wrap around (column C-1 neighbours column 0).
        rest_vertical: (R-1, C) rest distances ring i -> ring i+1 in each column, metres.
        rest_horizontal: (R, C) rest distances column j -> column j+1 (mod C) in each ring, metres.
        name: label used in error messages.
    """

    local: np.ndarray
    rest_vertical: np.ndarray
    rest_horizontal: np.ndarray
    name: str = "skirt"

    @classmethod
    def from_local(cls, local: np.ndarray, name: str = "skirt") -> "SkirtGrid":
        """Grid from (R, C, 3) pelvis-frame positions; rest distances are measured from them."""
        local = np.asarray(local, dtype=np.float64)
        if local.ndim != 3 or local.shape[2] != 3 or local.shape[0] < 2 or local.shape[1] < 3:
            raise ValueError(f"{name}: grid must be (rings >= 2, columns >= 3, 3), got {local.shape}")
        if not np.all(np.isfinite(local)):
            raise ValueError(f"{name}: grid positions contain non-finite values")
        rv, rh = edge_lengths(local)
        if np.any(rv <= 1e-9) or np.any(rh <= 1e-9):
            raise ValueError(f"{name}: grid has coincident neighbour particles (zero rest distance)")
        return cls(local, rv, rh, name)

    @property
    def shape(self) -> tuple[int, int]:
        """(rings, columns)."""
        return self.local.shape[0], self.local.shape[1]

    def place(self, pelvis_world: np.ndarray) -> np.ndarray:
        """(R, C, 3) world positions of the grid for a (4, 4) pelvis world transform."""
        T = check_transform(pelvis_world, f"{self.name}: pelvis_world")
        return transform_points(T, self.local)

    def faces(self) -> np.ndarray:
        """(2 (R-1) C, 3) triangles of the grid as a tube (indices into ``reshape(-1, 3)``)."""
        return grid_faces(*self.shape)


def edge_lengths(P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Neighbour distances of a (R, C, 3) grid: vertical (R-1, C) and horizontal (R, C) (wrapping)."""
    vert = np.linalg.norm(P[1:] - P[:-1], axis=-1)
    horiz = np.linalg.norm(np.roll(P, -1, axis=1) - P, axis=-1)
    return vert, horiz


def grid_faces(rings: int, columns: int) -> np.ndarray:
    """(2 (rings-1) columns, 3) int triangles of a tube grid, normals pointing outward.

    Particle (i, j) has flat index ``i * columns + j``; with columns counter-clockwise about +Z
    and ring 0 on top, the triangles (a, b, c) have outward normals.
    """
    i, j = np.meshgrid(np.arange(rings - 1), np.arange(columns), indexing="ij")
    a = i * columns + j
    b = i * columns + (j + 1) % columns
    c = (i + 1) * columns + j
    d = (i + 1) * columns + (j + 1) % columns
    tris = np.stack([np.stack([a, c, b], -1), np.stack([b, c, d], -1)], axis=2)
    return tris.reshape(-1, 3).astype(np.int64)


def skirt_from_measures(waist_circumference: float, hem_circumference: float, length: float,
                        rings: int = 20, columns: int = 48, waist_height: float = 0.0,
                        name: str = "skirt") -> SkirtGrid:
    """A conical skirt from tape measures, metres.

    Args:
        waist_circumference, hem_circumference: circumferences of the waistband and hem, metres.
        length: waistband to hem measured along the cloth (slant length), metres.
        rings, columns: grid resolution (ring 0 = waistband).
        waist_height: height of the waistband above the pelvis origin (pelvis +Z), metres.
    Returns:
        the grid in the pelvis frame, columns as in :mod:`.frame`.
    """
    for label, v in (("waist_circumference", waist_circumference),
                     ("hem_circumference", hem_circumference), ("length", length)):
        if not np.isfinite(v) or v <= 0:
            raise ValueError(f"{name}: {label} must be a positive length in metres, got {v}")
    if rings < 2 or columns < 3:
        raise ValueError(f"{name}: need rings >= 2 and columns >= 3, got {rings} x {columns}")
    rw = waist_circumference / (2 * np.pi)
    rh = hem_circumference / (2 * np.pi)
    if abs(rh - rw) >= length:
        raise ValueError(f"{name}: length {length} m is shorter than the radius difference "
                         f"{abs(rh - rw):.3f} m between waist and hem")
    drop = np.sqrt(length**2 - (rh - rw) ** 2)
    s = np.linspace(0.0, 1.0, rings)
    radius = rw + s * (rh - rw)
    z = waist_height - s * drop
    dirs = column_directions(columns)
    local = radius[:, None, None] * dirs[None, :, :]
    local[..., 2] = z[:, None]
    return SkirtGrid.from_local(local, name)
